"""Export a policy for a robot: the policy directory's ONNX graph, checked against the torch policy.

    python training/export.py policies/adaptive_gait/policy
    python training/export.py runs/NAME/policy --observations 10000 --json runs/NAME/onnx_parity.json
    python training/export.py OUT_DIR --from-sb3 runs/NAME --trust-pickle        # SB3 files first
    python training/export.py OUT_DIR --from-sb3 runs/NAME/checkpoints/step_X/model.zip --trust-pickle

Writes ``policy.onnx`` into the pickle-free policy directory ``DIR`` (and adds it to
``DIR/manifest.json``), or to ``--out``. The graph holds the whole deterministic policy:

    input  ``observation``  float64 (batch, observation_dim): the raw observation, exactly as the
                            environment (or quadctl.deploy's runner) builds it; float64 so that the
                            observation normalisation is computed in the precision it was in training
    output ``action``       float32 (batch, action_dim): the action the environment receives, in
                            the action space's bounds [-1, 1]

inside: the VecNormalize normalisation (mean, var, epsilon, clip), the actor's layers (float32),
the clipping to the action bounds (see quadctl/policy_format/onnx_graph.py).

Before writing, the graph is checked against the torch policy (bitwise SB3's ``predict``) on
``--observations`` observations recorded from rollouts of the torch policy in the policy's own
environment on validation terrains (seeds from 10000, perturbed starts): the largest absolute
action difference, one observation at a time as a robot runs it and in one batch, must not exceed
``--tolerance`` (1e-5); the figures are printed (and written with ``--json``).

``--from-sb3 SRC`` first converts stable-baselines3's files to the pickle-free format at ``DIR``:
a run or shipped-policy directory (``final_model.zip``, ``vec_normalize.pkl``, ``config.yaml``) or
a model zip (a checkpoint's ``model.zip`` takes ``config.yaml`` from its run). That unpickles the
files, which executes any code they hold, so it requires ``--trust-pickle``: do it once, for files
you made. Everything else here reads only the pickle-free format.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import torch

from quadctl.cli import ArgumentParser, command, nonnegative_float, output_path, positive_int
from quadctl.fileio import atomic_path, write_json_atomic
from quadctl.policy_format import ONNX_FILE, build_onnx, read_policy_dir, record_observations
from quadctl.policy_format.actor import TorchPolicy
from quadctl.policy_format.directory import add_file

#: Largest allowed |ONNX action - torch action| over the recorded observations.
TOLERANCE = 1e-5


def parity(data_policy: TorchPolicy, onnx_bytes: bytes, observations: np.ndarray) -> dict[str, float]:
    """Largest |ONNX - torch| action difference over ``observations``: one at a time and batched."""
    from quadctl.deploy.onnx_policy import OnnxPolicy

    onnx_policy = OnnxPolicy(onnx_bytes)
    torch_actions = np.array([data_policy(o) for o in observations], dtype=np.float64)
    single = np.array([onnx_policy(o) for o in observations], dtype=np.float64)
    batched = onnx_policy.batch(observations).astype(np.float64)
    return {
        "observations": len(observations),
        "max_abs_diff_single": float(np.abs(single - torch_actions).max()),
        "max_abs_diff_batched": float(np.abs(batched - torch_actions).max()),
        "bitwise_equal_single_fraction": float(np.mean(np.all(single == torch_actions, axis=1))),
    }


@command
def main(argv: list[str] | None = None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("directory", type=Path, help="the pickle-free policy directory (created with --from-sb3)")
    p.add_argument("--from-sb3", type=Path, metavar="SRC", help="first convert SB3 files at SRC into DIRECTORY")
    p.add_argument("--normalize", type=Path, help="with --from-sb3: the vec_normalize.pkl, if not beside the model")
    p.add_argument(
        "--trust-pickle",
        action="store_true",
        help="allow --from-sb3 to unpickle SB3's files (executes code from them: only files you made)",
    )
    p.add_argument(
        "--out", type=output_path, help="write the ONNX file here instead of into DIRECTORY (manifest untouched)"
    )
    p.add_argument(
        "--observations", type=positive_int, default=10_000, help="recorded observations of the parity check"
    )
    p.add_argument(
        "--tolerance", type=nonnegative_float, default=TOLERANCE, help="largest allowed |ONNX - torch| action"
    )
    p.add_argument("--json", type=output_path, help="write the parity figures here")
    args = p.parse_args(argv)

    if args.from_sb3 is not None:
        from quadctl.training.policies import export_policy

        export_policy(args.from_sb3, args.directory, normalize_path=args.normalize, trust=args.trust_pickle)
        print(f"wrote the pickle-free policy {args.directory} from {args.from_sb3}")
    data = read_policy_dir(args.directory)  # CheckpointErrors (missing, unverified files): one line
    onnx_bytes = build_onnx(data)
    # One torch thread: on a busy 2-core machine more threads spin against each other (~100x slower
    # per single observation); the actions are the same (checked on 300 observations).
    torch.set_num_threads(1)
    torch_policy = TorchPolicy(data)
    t0 = time.perf_counter()
    observations = record_observations(data.env, torch_policy, args.observations)
    figures = parity(torch_policy, onnx_bytes, observations)
    figures["tolerance"] = args.tolerance
    figures["seconds"] = time.perf_counter() - t0
    print(
        f"ONNX parity over {figures['observations']} recorded observations: max |ONNX - torch| "
        f"{figures['max_abs_diff_single']:.3g} one at a time, {figures['max_abs_diff_batched']:.3g} batched "
        f"(tolerance {args.tolerance:g}); {100 * figures['bitwise_equal_single_fraction']:.1f}% of the actions "
        "bitwise equal"
    )
    if args.json is not None:
        write_json_atomic(args.json, figures)
    if max(figures["max_abs_diff_single"], figures["max_abs_diff_batched"]) > args.tolerance:
        print("parity check failed: nothing written", file=sys.stderr)
        return 1
    if args.out is not None:
        with atomic_path(args.out) as tmp:
            tmp.write_bytes(onnx_bytes)
        print(f"wrote {args.out}")
    else:
        add_file(args.directory, ONNX_FILE, onnx_bytes)
        print(f"wrote {args.directory / ONNX_FILE} (listed in its manifest)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
