import pytest

from catchplan import params


@pytest.fixture(scope="session")
def p():
    """The default preset."""
    return params.load()
