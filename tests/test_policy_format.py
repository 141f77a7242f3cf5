"""The pickle-free policy format: nothing on a default load path runs code from a file, every file
is verified against its manifest, and the loaded policy acts bitwise as stable-baselines3 does.

Payload files are written here whose loading *would* run code (each writes a marker file): a
pickle, an SB3 model zip with a pickled entry, an npz with an object array, YAML with a
``!!python/object`` tag. Control tests show each payload fires when loaded the unsafe way, so the
refusal tests below them cannot pass by accident.
"""

from __future__ import annotations

import base64
import io
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import REPO_ROOT, load_script

from quadctl.envs.config import EnvConfig, TerrainConfig
from quadctl.errors import CheckpointError
from quadctl.policy_format import (
    ENV_FILE,
    MANIFEST_FILE,
    NETWORK_FILE,
    NORMALIZATION_FILE,
    POLICY_DIR,
    WEIGHTS_FILE,
    ManifestError,
    NetworkLayout,
    Normalization,
    PolicyFormatError,
    UntrustedPickleError,
    load_torch_policy,
    read_policy_dir,
    record_observations,
)
from quadctl.policy_format.manifest import manifest_bytes
from quadctl.training import TrainConfig, latest_checkpoint, list_checkpoints, load_policy, train, verify_checkpoint
from quadctl.training.policies import LoadedPolicy, export_policy, read_run_config

SHIPPED = REPO_ROOT / "policies" / "adaptive_gait"
needs_shipped = pytest.mark.skipif(
    not (SHIPPED / "final_model.zip").is_file() or not (SHIPPED / POLICY_DIR).is_dir(), reason="no shipped policy"
)


# ---------------------------------------------------------------------------------------------- payloads
class Payload:
    """Unpickling this object writes ``marker`` (what a malicious file could do instead)."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return (exec, (f"open({self.marker!r}, 'w').write('pwned')",))


def pickle_payload(marker: Path) -> bytes:
    return pickle.dumps(Payload(marker))


def zip_payload(marker: Path) -> bytes:
    """An SB3-style model zip whose ``data`` holds a cloudpickled entry (SB3 unpickles those)."""
    entry = {":type:": "<class 'gymnasium.spaces.box.Box'>", ":serialized:": base64.b64encode(pickle_payload(marker))}
    data = {"observation_space": {k: v.decode() if isinstance(v, bytes) else v for k, v in entry.items()}}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("data", json.dumps(data))
        z.writestr("_stable_baselines3_version", "2.9.2")
    return buf.getvalue()


def npz_payload(marker: Path) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, weights=np.array([Payload(marker)], dtype=object))
    return buf.getvalue()


def yaml_payload(marker: Path) -> str:
    return f"!!python/object/apply:builtins.exec [\"open({str(marker)!r}, 'w').write('pwned')\"]\n"


@pytest.fixture
def marker(tmp_path):
    path = tmp_path / "MARKER"
    yield path


def test_payloads_run_code_when_loaded_unsafely(marker):
    """Controls: each payload really executes when loaded the unsafe way."""
    from quadctl.training.checkpoints import load_model

    pickle.loads(pickle_payload(marker))
    assert marker.is_file()
    marker.unlink()
    zip_path = marker.with_name("payload.zip")
    zip_path.write_bytes(zip_payload(marker))
    with pytest.raises((CheckpointError, KeyError, ValueError, AttributeError, TypeError)):
        load_model(zip_path)  # the trusted SB3 load: it runs the payload before failing
    assert marker.is_file()
    marker.unlink()
    np.load(io.BytesIO(npz_payload(marker)), allow_pickle=True)["weights"]
    assert marker.is_file()
    marker.unlink()
    yaml.unsafe_load(yaml_payload(marker))
    assert marker.is_file()


# ---------------------------------------------------------------------------------------------- a tiny run
TINY = TrainConfig(
    env=EnvConfig(terrain=TerrainConfig(world=None, seeds=(0, 1)), episode_seconds=1.0, randomize=True),
    total_timesteps=512,
    n_envs=2,
    n_steps=128,
    batch_size=128,
    n_epochs=1,
    checkpoint_every=256,
    eval_every=512,
    eval_terrain_seeds=(10_000,),
    eval_seconds=0.2,
    net_arch=(8, 8),
)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("runs") / "tiny"
    train(TINY, run_dir, progress_bar=False)
    return run_dir


def test_a_run_writes_the_safe_format_beside_sb3_files(tiny_run):
    for name in ("final_model.zip", "vec_normalize.pkl", "policy/manifest.json", "policy/weights.safetensors"):
        assert (tiny_run / name).is_file(), name
    trained = load_policy(tiny_run)
    assert trained.source == "safe" and trained.directory == tiny_run / POLICY_DIR
    assert trained.env == TINY.env
    # The run's policy/ is its final model: same actions, bitwise, as SB3's files give.
    sb3 = LoadedPolicy(tiny_run / "final_model.zip", tiny_run / "vec_normalize.pkl")
    obs = record_observations(TINY.env, sb3, 200, seconds=1.0)
    a = np.array([sb3(o) for o in obs])
    b = np.array([trained.policy(o) for o in obs])
    assert a.dtype == b.dtype == np.float32
    assert np.array_equal(a.view(np.uint32), b.view(np.uint32))


def test_every_checkpoint_lists_every_file_and_holds_a_policy(tiny_run):
    ckpts = list_checkpoints(tiny_run)
    assert [c.name for c in ckpts] == ["step_0000000256", "step_0000000512"]
    for ckpt in ckpts:
        meta = verify_checkpoint(ckpt)
        on_disk = sorted(p.relative_to(ckpt).as_posix() for p in ckpt.rglob("*") if p.is_file())
        assert sorted(meta["files"]) == [n for n in on_disk if n != "meta.json"]
        assert "policy/weights.safetensors" in meta["files"] and "model.zip" in meta["files"]
        assert read_policy_dir(ckpt / POLICY_DIR).env == TINY.env


def test_verify_checkpoint_refuses_empty_and_partial_lists(tiny_run, tmp_path):
    ckpt = tmp_path / "ckpt"
    shutil.copytree(latest_checkpoint(tiny_run), ckpt)
    meta = json.loads((ckpt / "meta.json").read_text())
    (ckpt / "meta.json").write_text(json.dumps({**meta, "files": {}}))
    with pytest.raises(CheckpointError, match=r"meta\.json: lists no files"):
        verify_checkpoint(ckpt)
    partial = {k: v for k, v in meta["files"].items() if k != "policy/weights.safetensors"}
    (ckpt / "meta.json").write_text(json.dumps({**meta, "files": partial}))
    with pytest.raises(CheckpointError, match=r"policy/weights\.safetensors: not listed"):
        verify_checkpoint(ckpt)
    (ckpt / "meta.json").write_text(json.dumps(meta))
    (ckpt / "extra.pkl").write_bytes(b"x")
    with pytest.raises(CheckpointError, match=r"extra\.pkl: not listed"):
        verify_checkpoint(ckpt)
    (ckpt / "extra.pkl").unlink()
    assert verify_checkpoint(ckpt)["step"] == 512


def test_select_checkpoint_evaluates_policy_dirs_and_never_unpickles(tiny_run, tmp_path, marker):
    """Checkpoints whose SB3 files are payloads (meta.json re-signed to match, as an attacker could)
    are selected and exported from their policy/ alone: the payloads never run."""
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    from quadctl.fileio import sha256_file

    for ckpt in list_checkpoints(run):
        (ckpt / "model.zip").write_bytes(zip_payload(marker))
        (ckpt / "vec_normalize.pkl").write_bytes(pickle_payload(marker))
        meta = json.loads((ckpt / "meta.json").read_text())
        meta["files"] = {n: sha256_file(ckpt / n) for n in meta["files"]}
        (ckpt / "meta.json").write_text(json.dumps(meta))
    out = tmp_path / "exported"
    select = _script("select_checkpoint")
    assert select.main([str(run), "--trials", "1", "--seconds", "0.2", "--export", str(out)]) == 0
    assert not marker.exists()
    record = json.loads((out / "selection.json").read_text())
    assert [r["checkpoint"] for r in record["rows"]] == ["step_0000000256", "step_0000000512"]
    chosen = run / "checkpoints" / record["chosen"]["checkpoint"]
    for name in ("config.yaml", "command.txt", "versions.json", "timing.json", "learning_curve.csv"):
        assert (out / name).is_file(), name
    assert (out / "policy" / "weights.safetensors").read_bytes() == (chosen / "policy/weights.safetensors").read_bytes()
    assert load_policy(out).source == "safe"
    assert not marker.exists()


def test_select_checkpoint_converts_old_checkpoints_only_with_trust(tiny_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    from quadctl.fileio import sha256_file

    for ckpt in list_checkpoints(run):  # as written before the safe format (and the run state)
        shutil.rmtree(ckpt / POLICY_DIR)
        (ckpt / "run_state.json").unlink()
        meta = {"step": json.loads((ckpt / "meta.json").read_text())["step"]}
        meta["files"] = {n: sha256_file(ckpt / n) for n in ("model.zip", "vec_normalize.pkl")}
        (ckpt / "meta.json").write_text(json.dumps(meta))
    select = _script("select_checkpoint")
    assert select.main([str(run), "--trials", "1", "--seconds", "0.2"]) == 2  # one line, exit status 2
    out = tmp_path / "exported"
    assert select.main([str(run), "--trials", "1", "--seconds", "0.2", "--trust-pickle", "--export", str(out)]) == 0
    assert read_policy_dir(out / POLICY_DIR).env == TINY.env


# ---------------------------------------------------------------------------------------------- default paths
def _script(name):
    return load_script(f"training/{name}.py")


def _sb3_payload_dir(directory: Path, marker: Path) -> Path:
    directory.mkdir(parents=True)
    (directory / "final_model.zip").write_bytes(zip_payload(marker))
    (directory / "vec_normalize.pkl").write_bytes(pickle_payload(marker))
    (directory / "config.yaml").write_text(yaml.safe_dump(TINY.to_dict()))
    return directory


def test_load_policy_refuses_sb3_pickles_without_trust(tmp_path, marker):
    d = _sb3_payload_dir(tmp_path / "pickles", marker)
    for call in (
        lambda: load_policy(d),
        lambda: load_policy(d / "final_model.zip"),
        lambda: load_policy(d / "final_model.zip", normalize_path=d / "vec_normalize.pkl"),
        lambda: export_policy(d, tmp_path / "out"),
    ):
        with pytest.raises(UntrustedPickleError, match=r"final_model\.zip.*executes") as info:
            call()
        assert isinstance(info.value, CheckpointError)
    assert not marker.exists()


def test_evaluate_refuses_payload_model_and_normalize_files(tmp_path, marker, capsys):
    d = _sb3_payload_dir(tmp_path / "pickles", marker)
    evaluate = _script("evaluate")
    args = ["--model", str(d / "final_model.zip"), "--normalize", str(d / "vec_normalize.pkl")]
    args += ["--residual-model", "none", "--trials", "1", "--seconds", "0.1", "--json", str(tmp_path / "e.json")]
    assert evaluate.main(args) == 2
    (line,) = capsys.readouterr().err.splitlines()  # one line, no traceback
    assert line.startswith("evaluate.py: error: ") and "final_model.zip" in line
    assert not marker.exists() and not (tmp_path / "e.json").exists()


def test_payloads_beside_a_safe_policy_are_never_read(tmp_path, marker, tiny_run):
    d = _sb3_payload_dir(tmp_path / "run", marker)
    shutil.copytree(tiny_run / POLICY_DIR, d / POLICY_DIR)
    trained = load_policy(d)
    assert trained.source == "safe"
    trained.policy(np.zeros(trained.env.observation_dim))
    assert not marker.exists()


def test_yaml_with_python_tags_is_refused(tmp_path, marker):
    d = tmp_path / "run"
    d.mkdir()
    (d / "config.yaml").write_text(yaml_payload(marker))
    with pytest.raises(CheckpointError, match=r"config\.yaml: cannot be read as YAML"):
        read_run_config(d)
    assert not marker.exists()


def _resigned(directory: Path) -> None:
    """Rewrite the manifest to match the directory's files (an attacker can do that too)."""
    files = {p.name: p.read_bytes() for p in directory.iterdir() if p.name != MANIFEST_FILE}
    (directory / MANIFEST_FILE).write_bytes(manifest_bytes(files))


@pytest.mark.parametrize(
    ("name", "content"),
    [
        (WEIGHTS_FILE, pickle_payload),
        (WEIGHTS_FILE, npz_payload),
        (WEIGHTS_FILE, zip_payload),
        (ENV_FILE, lambda m: yaml_payload(m).encode()),
        (NORMALIZATION_FILE, lambda m: yaml_payload(m).encode()),
        (NETWORK_FILE, lambda m: yaml_payload(m).encode()),
        (NETWORK_FILE, pickle_payload),
    ],
)
def test_payloads_inside_a_policy_dir_are_refused_naming_the_file(tmp_path, marker, tiny_run, name, content):
    d = tmp_path / "policy"
    shutil.copytree(tiny_run / POLICY_DIR, d)
    (d / name).write_bytes(content(marker))
    _resigned(d)
    with pytest.raises(PolicyFormatError, match=rf"policy file {d / name}: ") as info:
        load_policy(d)
    assert isinstance(info.value, CheckpointError)
    assert not marker.exists()


def test_manifest_with_python_tags_is_refused(tmp_path, marker, tiny_run):
    d = tmp_path / "policy"
    shutil.copytree(tiny_run / POLICY_DIR, d)
    (d / MANIFEST_FILE).write_text(yaml_payload(marker))
    with pytest.raises(ManifestError, match=r"manifest\.json: not plain JSON"):
        load_policy(d)
    assert not marker.exists()


# ---------------------------------------------------------------------------------------------- the manifest
def test_manifest_refuses_missing_altered_unlisted_and_empty(tmp_path, tiny_run):
    def fresh(name):
        d = tmp_path / name
        shutil.copytree(tiny_run / POLICY_DIR, d)
        return d

    d = fresh("missing")
    (d / NORMALIZATION_FILE).unlink()
    with pytest.raises(ManifestError, match=r"normalization\.json: missing"):
        read_policy_dir(d)
    d = fresh("altered")
    data = bytearray((d / WEIGHTS_FILE).read_bytes())
    data[-1] ^= 1  # one bit of one weight
    (d / WEIGHTS_FILE).write_bytes(bytes(data))
    with pytest.raises(ManifestError, match=r"weights\.safetensors: altered"):
        read_policy_dir(d)
    d = fresh("unlisted")
    (d / "notes.txt").write_text("hello")
    with pytest.raises(ManifestError, match=r"notes\.txt: not listed"):
        read_policy_dir(d)
    d = fresh("subdirectory")
    (d / "extra").mkdir()
    with pytest.raises(ManifestError, match=r"extra: not listed"):
        read_policy_dir(d)
    d = fresh("empty")
    (d / MANIFEST_FILE).write_text(json.dumps({"format": "quadctl-policy", "version": 1, "files": {}}))
    with pytest.raises(ManifestError, match=r"manifest\.json: lists no files"):
        read_policy_dir(d)
    d = fresh("no_manifest")
    (d / MANIFEST_FILE).unlink()
    with pytest.raises(CheckpointError, match="no policy"):
        load_policy(d)  # no manifest: not a policy directory, and no SB3 files either
    with pytest.raises(ManifestError, match=r"manifest\.json: missing"):
        read_policy_dir(d)
    d = fresh("required_unlisted")
    (d / ENV_FILE).unlink()
    _resigned(d)
    with pytest.raises(ManifestError, match=r"env\.json: not listed .* the format requires it"):
        read_policy_dir(d)
    assert read_policy_dir(fresh("intact")).env == TINY.env


# ---------------------------------------------------------------------------------------------- bitwise
@needs_shipped
def test_shipped_policy_dir_is_bitwise_its_sb3_files_on_1000_recorded_observations():
    sb3 = LoadedPolicy(SHIPPED / "final_model.zip", SHIPPED / "vec_normalize.pkl")
    safe = load_policy(SHIPPED)
    assert safe.source == "safe" and safe.env == read_run_config(SHIPPED).env
    obs = record_observations(safe.env, sb3, 1000)
    assert obs.shape == (1000, 69) and len(np.unique(obs[:, 0])) > 900
    a = np.array([sb3(o) for o in obs])
    b = np.array([safe.policy(o) for o in obs])
    assert a.dtype == b.dtype == np.float32 and a.shape == b.shape == (1000, 16)
    assert np.array_equal(a.view(np.uint32), b.view(np.uint32))


@needs_shipped
def test_export_policy_reproduces_the_shipped_policy_dir(tmp_path):
    with pytest.raises(UntrustedPickleError, match="trust=True"):
        export_policy(SHIPPED, tmp_path / "untrusted")
    out = export_policy(SHIPPED, tmp_path / "policy", trust=True)
    for name in (WEIGHTS_FILE, NETWORK_FILE, NORMALIZATION_FILE, ENV_FILE):
        assert (out / name).read_bytes() == (SHIPPED / POLICY_DIR / name).read_bytes(), name
    assert load_torch_policy(out).data.env == read_run_config(SHIPPED).env


# ---------------------------------------------------------------------------------------------- checked at load
def test_negative_or_non_finite_variances_are_refused_at_load_naming_the_file(tiny_run, tmp_path):
    d = tmp_path / "policy"
    shutil.copytree(tiny_run / POLICY_DIR, d)
    norm = json.loads((d / NORMALIZATION_FILE).read_text())
    norm["var"][3] = -1.0
    (d / NORMALIZATION_FILE).write_text(json.dumps(norm))
    _resigned(d)
    n = len(norm["var"])
    with pytest.raises(PolicyFormatError, match=rf"{d / NORMALIZATION_FILE}: var\[3\] = -1\.0 \(1 of {n} invalid\); "):
        load_policy(d)
    # SB3's statistics (trusted: our own run's, altered here) get the same checks, naming the pickle.
    with open(tiny_run / "vec_normalize.pkl", "rb") as fh:
        vn = pickle.load(fh)
    vn.obs_rms.var[0] = np.nan
    vn.venv, vn.class_attributes, vn.returns = None, {}, None  # what pickling drops (loaded without them)
    bad = tmp_path / "vn.pkl"
    with open(bad, "wb") as fh:
        pickle.dump(vn, fh)
    with pytest.raises(
        CheckpointError, match=r"vn\.pkl: var\[0\] = nan \(1 of \d+ invalid\); allowed: finite numbers >= 0"
    ):
        LoadedPolicy(tiny_run / "final_model.zip", bad)


def test_a_config_that_does_not_match_the_model_names_the_file_and_both_sizes(tiny_run, tmp_path, capsys):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["env"]["action"] = "residual"  # 65 observations, 12 actions; the model has 69, 16
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    expected = (
        f"{run / 'config.yaml'}: its environment has observation 65, action 12 (residual action, reference "
        f"observation), but {run / 'checkpoints'}"
    )
    assert _script("select_checkpoint").main([str(run), "--trials", "1", "--seconds", "0.2"]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert expected in line and "network.json has observation 69, action 16" in line
    with pytest.raises(CheckpointError, match=r"config\.yaml: its environment has observation 65, action 12 .*"
                       r"final_model\.zip has observation 69, action 16"):  # fmt: skip
        load_policy(run / "final_model.zip", trust=True)


def test_an_observation_of_another_length_is_refused_by_the_policy(tiny_run):
    from quadctl.policy_format import ObservationShapeError

    trained = load_policy(tiny_run)
    with pytest.raises(ObservationShapeError, match=r"shape \(65,\); this policy takes observations of length 69"):
        trained.policy(np.zeros(65))


def test_observations_of_the_wrong_axes_or_not_finite_are_typed_errors(tiny_run):
    """One observation to a call, a batch to batch(), finite entries: else a typed error naming what
    is allowed (not torch's reshape or matmul error, and not a NaN action)."""
    from quadctl.policy_format import ObservationShapeError, ObservationValueError

    policy = load_policy(tiny_run).policy
    with pytest.raises(ObservationShapeError, match=r"shape \(2, 69\); allowed for a call: shape \(69,\)$"):
        policy(np.zeros((2, 69)))
    for obs in (np.zeros(69), np.zeros((1, 2, 69))):
        with pytest.raises(ObservationShapeError, match=r"allowed for batch\(\): shape \(batch, 69\)$"):
            policy.batch(obs)
    bad = np.zeros(69)
    bad[[3, 40]] = np.nan, np.inf
    with pytest.raises(ObservationValueError, match=r"2 NaN or infinite entries \(flat indices \[3, 40\]\)"):
        policy(bad)
    with pytest.raises(ObservationValueError, match=r"flat indices \[72\]"):
        policy.batch(np.stack([np.zeros(69), np.r_[np.zeros(3), np.nan, np.zeros(65)]]))
    assert policy.batch(np.zeros((2, 69))).shape == (2, 16) and policy(np.zeros(69)).shape == (16,)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: Normalization(["1.0"], [1.0], 10.0, 1e-8),
            r"normalization\.json: mean holds <U3 values; allowed: numbers",
        ),
        (lambda: Normalization([0.0], [True], 10.0, 1e-8), r"var holds bool values"),
        (lambda: Normalization([0.0], [1.0], True, 1e-8), r"clip = True; allowed: a finite number > 0"),
        (lambda: NetworkLayout(3, 1, "64", "tanh", (-1.0,), (1.0,)), r"net_arch = '64'; allowed: a list of integers"),
        (
            lambda: NetworkLayout(3, 1, (8,), "tanh", ("-1",), (1.0,)),
            r"action_low = \('-1',\); allowed: 1 finite numbers",
        ),
        (lambda: NetworkLayout(3, True, (8,), "tanh", (-1.0,), (1.0,)), r"action_dim = True; allowed: an integer >= 1"),
        (lambda: NetworkLayout(3, 1, (8,), "gelu", (-1.0,), (1.0,)), r"activation 'gelu'; allowed: \['tanh', 'relu'\]"),
    ],
)
def test_policy_format_values_are_checked_when_built(make, message):
    with pytest.raises(PolicyFormatError, match=message):
        make()
