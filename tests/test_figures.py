"""What figures and sweep tables say: units, slices, labels counted from 0, legends and titles
inside the figure."""

import pathlib

import pytest

import cdpr

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def test_sweep_tables_and_plots_name_their_units(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from cdpr.design.plots import plot_sweep
    from cdpr.design.spec import load_spec
    from cdpr.design.runner import sweep
    from cdpr.design.table import format_sweep

    spec = load_spec(EXAMPLES / "seed_planar_frame_width_sweep.toml")
    table = sweep(spec.designs, spec.metrics)
    text = format_sweep(table, planar=True)
    header = text.splitlines()[0]
    assert "feasible_volume [m²]" in header and "feasible_fraction [%]" in header and "tension_min [N]" in header
    assert "SI units" in text.splitlines()[-1]
    # Errors are printed in mm (the CSV keeps metres).
    spec = load_spec(EXAMPLES / "seed_planar_pulley_radius_sweep.toml")
    table = sweep(spec.designs, spec.metrics)
    lines = format_sweep(table, planar=True).splitlines()
    assert "error_max [mm]" in lines[0]
    first = float(lines[1].split()[2])
    assert first == pytest.approx(1e3 * table["error_max"][0], rel=1e-5) and 21 < first < 22
    fig = plot_sweep(table, params=spec.designs.names, planar=True)
    for ax in fig.axes:
        if "[%]" in ax.get_ylabel():
            assert ax.get_ylim() == (-3, 103)   # a constant 100 % is not a 96–104 % panel
    assert not any("planar" in ax.get_ylabel() for ax in fig.axes)


@pytest.fixture
def agg():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def _texts(fig):
    out = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    return [t for t in out if t]


def _inside_figure(fig, artist):
    fig.canvas.draw()
    box = artist.get_window_extent(fig.canvas.get_renderer())
    return box.x0 >= -1 and box.y0 >= -1 and box.x1 <= fig.bbox.width + 1 and box.y1 <= fig.bbox.height + 1


def test_robot_figures_count_from_0_and_say_their_model(agg):
    from cdpr import plot

    fig = plot.robot(cdpr.presets.example_6dof())
    texts = _texts(fig)
    assert any("no pulleys: point model" in t for t in texts) and not any("pulley model" in t for t in texts)
    assert "cable 0" in " ".join(texts) and "cable 8" not in " ".join(texts)
    fig = plot.robot(cdpr.presets.seed_planar())
    assert any(t.strip() == "cable 0" for t in _texts(fig)) and any(t.strip() == "cable 1" for t in _texts(fig))
    ax = fig.axes[0]
    box = [p for p in ax.patches if p.get_label().startswith("frame")][0]
    assert box.get_height() == pytest.approx(600) and box.get_y() == 0   # a box from the floor, not a line
    # No legend inside the panel, where it could cover an anchor; none cut at the figure's edge.
    assert ax.get_legend() is None and fig.legends and _inside_figure(fig, fig.legends[0])


def test_workspace_figures_state_the_slice_and_the_background(agg):
    from cdpr import plot

    robot = cdpr.Robot.from_file(EXAMPLES / "planar_1r2t.toml")
    fig = plot.workspace(robot, cdpr.workspace.grid(robot, resolution=0.05))
    texts = " ".join(_texts(fig))
    assert "φ = 0 rad" in texts and "grid step" in texts and "grid point, not feasible" in texts
    ax = fig.axes[0]
    legend = ax.get_legend()
    fig.canvas.draw()
    box = legend.get_window_extent(fig.canvas.get_renderer())
    anchors = ax.transData.transform(robot.frame_anchors)
    assert not any(box.contains(*a) for a in anchors)
    robot = cdpr.presets.seed_spatial()
    fig = plot.workspace(robot, cdpr.workspace.grid(robot, resolution=0.03))
    texts = " ".join(_texts(fig))
    assert "vertical slice y = 0 mm" in texts and "horizontal slice z = 300 mm" in texts and "φz = 0 rad" in texts
    volume = [a for a in fig.axes if a.name == "3d"][0]
    assert all(len(axis.get_major_locator()()) <= 6 for axis in (volume.xaxis, volume.yaxis, volume.zaxis))


def test_error_map_titles_fit(agg):
    from cdpr import plot

    robot = cdpr.presets.seed_planar()
    fig = plot.error_maps([("seed_planar_conventional", cdpr.study.error_map(robot, resolution=0.05))],
                          title="seed_planar_conventional: positioning error of a point-model controller")
    assert _inside_figure(fig, fig._suptitle)


def test_study_figure_explains_its_floor(agg):
    from cdpr import plot

    rows = cdpr.study.run_study(beyond=False, duration=0.5, rate=20.0)
    fig = plot.study(rows)
    assert any("an error of exactly 0" in t for t in _texts(fig))
