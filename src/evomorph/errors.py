"""The errors a user can fix: bad input (file, JSON, config, argument), and a file that cannot
be written (disk full, read-only folder). The CLI turns either into exit status 2 and one
message on stderr."""


class InputError(ValueError):
    """Bad input; the message says which key/path/value is wrong and what is allowed."""


class WriteError(InputError):
    """A file or folder could not be written (no space left, read-only, no permission); the
    message names the path. Whatever was written before is intact (writes are atomic)."""
