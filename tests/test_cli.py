from helpers import run_rmini


def test_help_lists_the_commands():
    result = run_rmini("--help")
    assert result.returncode == 0
    assert "model" in result.stdout and "bench-ik" in result.stdout


def test_model_check_passes_and_prints_the_eq41_solutions():
    result = run_rmini("model", "check")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "eq. 4.1 initial pose reachable" in result.stdout
    assert "0 failed" in result.stdout


def test_model_generate_check_reports_up_to_date():
    result = run_rmini("model", "generate", "--check")
    assert result.returncode == 0 and "up to date" in result.stdout


def test_bad_benchmark_argument_is_one_line_exit_2():
    result = run_rmini("bench-ik", "--targets", "-3")
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "--targets must be positive" in result.stderr
