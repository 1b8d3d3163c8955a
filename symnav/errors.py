"""The one exception type for bad user input.

Every bad input ends as a :class:`SymnavError` whose message is one sentence naming the input and the fix;
the command line prints it without a traceback and exits with status 2.
"""


class SymnavError(Exception):
    """A user-facing error: ``str(err)`` is one clear sentence naming the input and what to do."""
