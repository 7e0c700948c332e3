"""The one exception family of catchplan: bad input the user can mend.

Every message is one line that names the value, says what is wrong and, where there is
one, the valid range. The command line prints it and exits with status 2.
"""


class CatchplanError(ValueError):
    """Bad input: a value out of range, an unknown name, an unreachable request."""


class OutOfReach(CatchplanError):
    """What the hand cannot do at a set-up (no root angle gives the wanted direction): a
    result that a sweep or the referee records as unreachable, where any other
    :class:`CatchplanError` is bad input and stops the run."""
