"""The one kind of error a user sees: one line, `error: SOURCE: KEY: reason`.

The CLI prints `line()` on stderr and exits with code 2; the Python API
raises the same exception, whose message is that line. SOURCE is the file
the problem is in (or `command line` for an option); KEY is the spec key,
option or argument at fault, `(file)` when the file as a whole is.
"""


def one_line(name):
    """A file name as it goes into a one-line message: with a control character (a newline, a tab) in it,
    quoted with Python's escapes, so that the line stays one line."""
    return repr(name) if any(ord(c) < 32 or ord(c) == 127 for c in name) else name


class UserError(Exception):
    """A problem with what the user asked for: reported in one line, exit 2."""

    def __init__(self, source, key, reason):
        self.source, self.key, self.reason = one_line(str(source)), key or "(file)", reason
        super().__init__(self.line())

    def line(self):
        return f"error: {self.source}: {self.key}: {self.reason}"


class SpecError(UserError):
    """A spec that cannot be read or does not validate."""


COMMAND_LINE = "command line"


class Interrupted(Exception):
    """A signal (SIGTERM, SIGINT) asked the run to stop: nothing is written."""
