"""Errors that the CLI turns into one line on stderr and exit code 2."""


class UserError(Exception):
    """A problem with what the user asked for: reported in one line, exit 2."""

    def __init__(self, source, key, reason):
        self.source, self.key, self.reason = str(source), key, reason
        super().__init__(self.line())

    def line(self):
        where = f"{self.source}: {self.key}" if self.key else self.source
        return f"{where}: {self.reason}"


class SpecError(UserError):
    """A spec that cannot be read or does not validate."""
