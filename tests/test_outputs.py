"""Atomic writes, the figure style and metrics files."""

from __future__ import annotations

import json
import stat

import matplotlib.pyplot as plt
import pytest

from analysis import atomic, paths, plotting, reporting


def test_atomic_path_leaves_nothing_behind_on_error(tmp_path):
    target = tmp_path / "sub" / "metrics.json"
    target.parent.mkdir()
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert sorted(p.name for p in target.parent.iterdir()) == ["metrics.json"]


def test_atomic_path_creates_folders_and_hides_the_temporary_file(tmp_path):
    target = tmp_path / "a" / "b" / "fig.png"
    with atomic.atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.name.startswith(".fig.png.") and tmp.suffix == ".tmp"
        assert not list(target.parent.glob("*.png"))
        tmp.write_bytes(b"x")
    assert target.read_bytes() == b"x"
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)


def test_atomic_path_replaces_or_leaves_target(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    target.chmod(0o640)
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            tmp.write_text("half")
            assert tmp.parent == tmp_path and tmp.name.startswith(".f.txt.") and tmp.name.endswith(".tmp")
            raise RuntimeError("crash")
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["f.txt"]
    with atomic.atomic_open(target, "w") as f:
        f.write("new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640  # permissions of the replaced file are kept
    with atomic.atomic_open(tmp_path / "g.bin", "wb", fsync=True) as f:
        f.write(b"\x00\x01")
    assert (tmp_path / "g.bin").read_bytes() == b"\x00\x01"
    with pytest.raises(ValueError):
        with atomic.atomic_open(target, "r"):
            pass


def test_json_writer_refuses_nan(tmp_path):
    with pytest.raises(ValueError):
        atomic.write_json_atomic(tmp_path / "m.json", {"x": float("nan")})
    assert not (tmp_path / "m.json").exists()


def test_save_figure_writes_png_and_pdf_with_the_data_source(tmp_path):
    fig, ax = plotting.new_figure()
    ax.plot([0, 1], [1, 0])
    out = plotting.save_figure(fig, "ch/demo", data_source="synthetic cohort", root=tmp_path)
    assert [p.relative_to(tmp_path).as_posix() for p in out] == ["ch/demo.png", "ch/demo.pdf"]
    assert out[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out[1].read_bytes()[:5] == b"%PDF-"
    assert not plt.get_fignums()


def test_save_figure_pdf_is_reproducible(tmp_path):
    def make(root):
        fig, ax = plotting.new_figure()
        ax.plot([0, 1, 2], [1, 0, 1])
        return plotting.save_figure(fig, "r", root=root, formats=("pdf",))[0].read_bytes()

    assert make(tmp_path / "a") == make(tmp_path / "b")


def test_save_figure_rejects_extensions(tmp_path):
    fig, _ = plotting.new_figure()
    with pytest.raises(ValueError, match="extension"):
        plotting.save_figure(fig, "x.png", root=tmp_path)
    plt.close(fig)


def test_style_is_applied_and_headless():
    import matplotlib

    assert matplotlib.get_backend().lower() == "agg"
    assert plt.rcParams["axes.spines.top"] is False


def test_write_metrics_states_source_profile_and_parameters(tmp_path):
    import numpy as np

    p = reporting.write_metrics(
        "ch",
        {"rmse_deg": np.float32(1.5), "ok": np.bool_(True), "ci": (1, 2), "missing": float("nan")},
        data_source="synthetic cohort",
        profile="smoke",
        parameters={"seed": 3},
        root=tmp_path,
    )
    m = json.loads(p.read_text())
    assert m == {
        "data_source": "synthetic cohort",
        "profile": "smoke",
        "metrics": {"rmse_deg": 1.5, "ok": True, "ci": [1, 2], "missing": None},
    }
    prov = json.loads((tmp_path / "ch" / "provenance.json").read_text())
    assert prov["parameters"] == {"seed": 3} and prov["profile"] == "smoke"
    with pytest.raises(ValueError, match="data_source"):
        reporting.write_metrics("ch", {}, data_source="", profile="smoke", parameters={}, root=tmp_path)


def test_paths_are_inside_the_project():
    for p in (paths.RAW_DIR, paths.INTERIM_DIR, paths.PROCESSED_DIR, paths.NOTEBOOKS_DIR):
        assert p.is_relative_to(paths.PROJECT_ROOT)
    assert paths.relative_to_root(paths.RAW_DIR / "x.csv") == "data/raw/x.csv"
