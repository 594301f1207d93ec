"""The run-file contract: one prefix rule, sets written together, foreign files refused."""
import json
from dataclasses import dataclass

import numpy as np
import pytest

from runfiles import (EndState, OutputLocationError, RunFileError, RunPaths, RunRecord,
                      atomic_write, check_output_dir, check_output_file, config_from_dict,
                      read_end_state, read_run, write_run)
from runfiles.checkpoint import load_checkpoint, save_checkpoint
from runfiles.fitfile import load_fit, save_fit, source_config


def _record():
    t = np.linspace(0, 1, 11)
    end = EndState(1.0, np.arange(4.0), -np.arange(4.0), None, 2.5, "mesh-key")
    return RunRecord(t, np.vstack([np.sin(t), np.cos(t), t]), {"config": {"delta_prime": 0.1}}, end)


@pytest.mark.parametrize("given", ["runs/dp0.1", "runs/dp0.1.npz", "runs/dp0.1.json",
                                   "runs/dp0.1.csv", "runs/dp0.1.ckpt.npz"])
def test_one_prefix_rule(given):
    p = RunPaths.from_prefix(given)
    assert str(p.npz) == "runs/dp0.1.npz" and str(p.checkpoint) == "runs/dp0.1.ckpt.npz"
    assert str(p.fields) == "runs/dp0.1_fields.xdmf"


def test_empty_prefix_is_refused():
    with pytest.raises(OutputLocationError, match="empty"):
        RunPaths.from_prefix("")


def test_run_set_round_trip_and_csv_header(tmp_path):
    paths = RunPaths.from_prefix(tmp_path / "a" / "run")
    written = write_run(paths, _record())
    assert written[-1] == paths.json and set(paths.outputs()) <= set(written)
    back = read_run(tmp_path / "a" / "run")
    assert np.array_equal(back.w_nm, _record().w_nm) and back.end.pump_phase_rad == 2.5
    assert back.meta["run_id"] == str(np.load(paths.npz)["run_id"])
    assert paths.csv.read_text().splitlines()[0] == "time_us,w0_nm,w1_nm,w2_nm"
    assert read_end_state(paths.npz, "mesh-key").t_us == 1.0
    with pytest.raises(RunFileError, match="another mesh"):
        read_end_state(paths.npz, "other")
    assert not list(paths.stem.parent.glob(".*"))      # no temporary file left


def test_a_json_from_another_run_is_detected(tmp_path):
    a, b = RunPaths.from_prefix(tmp_path / "a"), RunPaths.from_prefix(tmp_path / "b")
    write_run(a, _record())
    write_run(b, _record())
    b.json.replace(a.json)
    with pytest.raises(RunFileError, match="different runs"):
        read_run(a.stem)


def test_a_failing_writer_leaves_nothing(tmp_path):
    paths = RunPaths.from_prefix(tmp_path / "run")

    def boom():
        raise RuntimeError("disk full")
    with pytest.raises(RuntimeError):
        write_run(paths, _record(), [boom])
    assert list(tmp_path.iterdir()) == []
    target = tmp_path / "kept.txt"
    target.write_text("old")
    with pytest.raises(ZeroDivisionError):
        atomic_write(target, lambda tmp: 1 / 0)
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["kept.txt"]


@pytest.mark.parametrize("content, needle", [(b"PK\x03\x04truncated", "not a readable"),
                                             (b"", "not a readable")])
def test_truncated_files_are_refused(tmp_path, content, needle):
    (tmp_path / "run.npz").write_bytes(content)
    with pytest.raises(RunFileError, match=needle):
        read_run(tmp_path / "run")


def test_foreign_npz_and_checkpoints(tmp_path):
    np.savez(tmp_path / "plain.npz", x=np.ones(3))
    with pytest.raises(RunFileError, match="not a run file"):
        read_run(tmp_path / "plain.npz")
    with pytest.raises(RunFileError, match="not a chiral-plates checkpoint"):
        load_checkpoint(tmp_path / "plain.npz", "key")
    save_checkpoint(tmp_path / "c.ckpt.npz", "key-a", {"t": 1.0, "x": np.ones(2)})
    assert load_checkpoint(tmp_path / "c.ckpt.npz", "key-a", ("t", "x"))["t"] == 1.0
    with pytest.raises(RunFileError, match="another configuration"):
        load_checkpoint(tmp_path / "c.ckpt.npz", "key-b")
    with pytest.raises(RunFileError, match="lacks a"):
        load_checkpoint(tmp_path / "c.ckpt.npz", "key-a", ("a",))


def test_fit_file_carries_its_source(tmp_path):
    fit = {"alpha": 0.05, "delta": 0.09, "epsilon": 0.01, "omega": 1.05, "R_star_nm": 2.5,
           "source": {"path": "runs/d01.npz", "config": {"delta_prime": 0.1}}}
    save_fit(tmp_path / "fit.json", fit)
    back = load_fit(tmp_path / "fit.json")
    assert source_config(back)["delta_prime"] == 0.1
    (tmp_path / "other.json").write_text(json.dumps({"alpha": 1}))
    with pytest.raises(RunFileError, match="not a fit"):
        load_fit(tmp_path / "other.json")
    with pytest.raises(RunFileError, match="no fit file"):
        load_fit(tmp_path / "missing.json")


def test_output_locations_are_checked_before_work(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputLocationError, match="is a directory"):
        check_output_file(tmp_path)
    with pytest.raises(OutputLocationError, match="which is a file"):
        check_output_file(tmp_path / "file" / "out.png")
    with pytest.raises(OutputLocationError, match="not a directory"):
        check_output_dir(tmp_path / "file")
    assert check_output_file(tmp_path / "new" / "deep" / "out.png")   # creatable is fine


@dataclass(frozen=True)
class _Config:
    steps: int = 100
    rate: float = 1.0
    name: str = "x"
    flag: bool = True
    gamma: float | None = None


@pytest.mark.parametrize("values, needle", [
    ({"steps": 50.5}, "steps must be int"), ({"steps": True}, "steps must be int"),
    ({"flag": "no"}, "flag must be bool"), ({"name": 3}, "name must be str"),
    ({"rate": "fast"}, "rate must be float"), ({"rate": float("nan")}, "finite"),
    ({"bogus": 1}, "unknown configuration keys"), ({"gamma": "2"}, "gamma must be float or none"),
])
def test_typed_configs_refuse_wrong_types(values, needle):
    with pytest.raises(ValueError, match=needle):
        config_from_dict(_Config, values)


def test_typed_configs_store_an_int_as_the_float_it_means():
    c = config_from_dict(_Config, {"rate": 2, "gamma": 3, "steps": 7})
    assert isinstance(c.rate, float) and isinstance(c.gamma, float) and c.steps == 7


@pytest.mark.parametrize("change, needle", [
    (lambda r: setattr(r, "w_nm", r.w_nm[:, :5]), "do not match 11 times"),
    (lambda r: setattr(r, "time_us", r.time_us[::-1].copy()), "do not increase"),
    (lambda r: r.w_nm.__setitem__((0, 3), np.nan), "not finite"),
    (lambda r: r.meta.update(mesh={"regions": 5}), "3 traces where RUN.json (its mesh) says 5"),
    (lambda r: r.meta.update(results={"steady_amplitude_nm": [1.0, 2.0]}),
     "(its steady amplitudes) says 2"),
    (lambda r: r.meta.update(status="completed", config={"duration_us": 30.0,
                                                          "output_interval_us": 0.1}),
     "span 1 µs where RUN.json says a completed run of 30 µs"),
])
def test_a_run_whose_metadata_contradicts_its_traces_is_refused(tmp_path, change, needle):
    """The set written whole, then its traces or its RUN.json changed behind the writer."""
    paths = RunPaths.from_prefix(tmp_path / "run")
    write_run(paths, _record())
    record = _record()
    record.meta = json.loads(paths.json.read_text())
    change(record)
    arrays = dict(np.load(paths.npz))
    np.savez(paths.npz, **{**arrays, "time_us": record.time_us, "w_nm": record.w_nm})
    paths.json.write_text(json.dumps(record.meta))
    with pytest.raises(RunFileError, match="run.npz: ") as e:
        read_run(tmp_path / "run")
    assert needle in str(e.value)
