"""`uavsim plot RUN` is tools/plot.py (the same code): the same figures, the same one-line
errors with exit 2, its --help."""
import os
import subprocess

FIGURES = ["fig7_plan.png", "fig8_slot_distance.png", "fig9_min_separation.png"]


def test_uavsim_plot_writes_the_figures_tools_plot_writes(uavsim_bin, sim_run, tmp_path):
    run = sim_run("paper_fig7.json")
    out = tmp_path / "plots"
    res = subprocess.run([uavsim_bin, "plot", run, "--out", str(out), "--to", "60"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    for f in FIGURES:
        assert (out / f).is_file(), (f, sorted(os.listdir(out)))


def test_uavsim_plot_errors_are_plots(uavsim_bin, tmp_path):
    res = subprocess.run([uavsim_bin, "plot", str(tmp_path / "no_such_run")],
                         capture_output=True, text=True)
    assert res.returncode == 2, res.stdout + res.stderr
    assert res.stderr.startswith("plot: error: "), res.stderr
    assert "no_such_run" in res.stderr


def test_uavsim_plot_help_is_plot_help(uavsim_bin):
    res = subprocess.run([uavsim_bin, "plot", "--help"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "--from" in res.stdout and "--to" in res.stdout
