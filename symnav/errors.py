"""The one exception type for bad user input, and the "did you mean ...?" hint of its messages.

Every bad input ends as a :class:`SymnavError` whose message is one sentence naming the input and the fix;
the command line prints it without a traceback and exits with status 2.
"""

from difflib import get_close_matches


class SymnavError(Exception):
    """A user-facing error: ``str(err)`` is one clear sentence naming the input and what to do."""


def did_you_mean(word: str, choices) -> str:
    """``" (did you mean 'x'?)"`` for the one choice ``word`` begins, else the closest to it (difflib), else
    ``""``: the hint every "unknown name" error appends after naming the input."""
    choices = [str(c) for c in choices]
    begun = [c for c in choices if word and c.startswith(word)]
    close = begun if len(begun) == 1 else get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
