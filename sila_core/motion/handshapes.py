"""What the manual alphabets of every hand share (`alphabet` on `paper15`, `alphabet_human23`):
the source of their handshapes, the fingertips' names and the look-up of a character."""

from __future__ import annotations

from sila_core.errors import ConfigError

ASL_SOURCE = "ASL University (Lifeprint), American manual alphabet and numbers 0-10 charts"
TIP_NAMES = ("thumb", "index", "middle", "ring", "pinky")


def lookup(table: dict, char: str):  # noqa: ANN201
    """The entry of `table` (a letter's or digit's) for `char`, in either case."""
    key = char.upper()
    if key not in table:
        raise ConfigError(f"character {char!r} has no handshape, expected a letter A-Z or a digit 0-9")
    return table[key]
