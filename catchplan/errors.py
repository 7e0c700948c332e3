"""The one exception family of catchplan: bad input the user can mend.

Every message is one line that names the value, says what is wrong and, where there is
one, the valid range. The command line prints it and exits with status 2.
"""


class CatchplanError(ValueError):
    """Bad input: a value out of range, an unknown name, an unreachable request."""
