"""The error a user can fix: bad input (file, JSON, config, argument). The CLI turns it into
exit status 2 and one message on stderr."""


class InputError(ValueError):
    """Bad input; the message says which key/path/value is wrong and what is allowed."""
