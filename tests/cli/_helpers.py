"""What the CLI tests share."""

from click.testing import CliRunner

from catchplan.cli import cli


def run(runner: CliRunner, *args):
    return runner.invoke(cli, list(args), catch_exceptions=False)


def assert_bad_input(result, fragment: str) -> None:
    """One line on stderr naming the problem, nothing on stdout, exit status 2."""
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    err = result.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith("catchplan: error:")
    assert fragment in err, err
