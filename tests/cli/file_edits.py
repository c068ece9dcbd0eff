"""Bad input files made from good ones: one exact, checked replacement in a built-in file."""


def edited(text: str, old: str, new: str) -> str:
    """``text`` with its first ``old`` replaced by ``new``; ``old`` must be there, so that an
    edit of the built-in file cannot silently turn a bad-input test into a good-input one."""
    assert old in text, old
    return text.replace(old, new, 1)
