import catchplan

# before anything loads numpy: the committed records' numerics (catchplan._numerics)
catchplan.pin_numerics()

import pytest  # noqa: E402

from catchplan import params  # noqa: E402


@pytest.fixture(scope="session")
def p():
    """The default preset."""
    return params.load()


@pytest.fixture(scope="session")
def paper_p():
    """The default preset with the paper's point finger (:data:`catchplan.outputs.fit.PAPER_FINGER`),
    the one its printed values were computed with."""
    from catchplan.outputs.fit import PAPER_FINGER

    return params.load(overrides=PAPER_FINGER)
