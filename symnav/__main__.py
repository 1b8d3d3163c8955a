"""``python -m symnav`` (also the entry point for ``torchrun -m symnav train ...``)."""

from symnav.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
