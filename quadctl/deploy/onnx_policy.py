"""The ONNX policy (``policy.onnx``, :mod:`quadctl.policy_format.onnx_graph`) on onnxruntime:
raw observation in, the action the environment receives out. Needs NumPy and onnxruntime only."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from quadctl.errors import MissingExtraError
from quadctl.policy_format.errors import PolicyFormatError

try:
    import onnxruntime as ort
    from onnxruntime.capi import onnxruntime_pybind11_state as _ort_state
except ImportError as exc:  # the deploy extra
    raise MissingExtraError("onnxruntime", "deploy", "quadctl.deploy") from exc

#: onnxruntime's errors for a model it cannot load or run.
_ORT_ERRORS: tuple[type[Exception], ...] = tuple(
    getattr(_ort_state, n)
    for n in (
        "Fail",
        "InvalidArgument",
        "InvalidProtobuf",
        "InvalidGraph",
        "NoModel",
        "NotImplemented",
        "RuntimeException",
        "EngineError",
    )
    if hasattr(_ort_state, n)
)


class OnnxPolicy:
    """Observation -> action through onnxruntime on the CPU.

    Args:
        model: the bytes of ``policy.onnx``.
        path: how errors name the model.
        threads: onnxruntime intra-op threads (1: lowest latency for one small observation).

    Attributes:
        observation_dim, action_dim: sizes read from the graph's input and output.

    One observation (:meth:`__call__`) runs through buffers bound to the session once (ONNX
    Runtime's I/O binding: no allocation per call; 10 us a call instead of 13.5 us here), so an
    instance serves one caller at a time; :meth:`batch` allocates per call.
    """

    def __init__(self, model: bytes, path: Path | str = "policy.onnx", threads: int = 1) -> None:
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        try:
            self.session = ort.InferenceSession(model, options, providers=["CPUExecutionProvider"])
        except _ORT_ERRORS as exc:
            raise PolicyFormatError(path, f"not an ONNX model onnxruntime can run ({exc})") from exc
        inputs, outputs = self.session.get_inputs(), self.session.get_outputs()
        shape_in = inputs[0].shape if len(inputs) == 1 else None
        shape_out = outputs[0].shape if len(outputs) == 1 else None
        if (
            shape_in is None
            or shape_out is None
            or inputs[0].type != "tensor(double)"
            or outputs[0].type != "tensor(float)"
            or len(shape_in) != 2
            or len(shape_out) != 2
            or not isinstance(shape_in[1], int)
            or not isinstance(shape_out[1], int)
        ):
            raise PolicyFormatError(
                path, "graph must map one float64 (batch, observation_dim) input to one float32 (batch, action_dim)"
            )
        self._input = inputs[0].name
        self._output = [outputs[0].name]
        self.observation_dim = int(shape_in[1])
        self.action_dim = int(shape_out[1])
        self._x = np.zeros((1, self.observation_dim))
        self._y = np.zeros((1, self.action_dim), dtype=np.float32)
        self._binding = self.session.io_binding()
        self._binding.bind_cpu_input(self._input, self._x)
        self._binding.bind_output(outputs[0].name, "cpu", 0, np.float32, list(self._y.shape), self._y.ctypes.data)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """(action_dim,) float32 action of one (observation_dim,) raw observation (a new array)."""
        self._x[0] = np.asarray(obs, dtype=np.float64).reshape(self.observation_dim)  # no broadcasting
        self.session.run_with_iobinding(self._binding)
        return self._y[0].copy()

    def batch(self, obs: np.ndarray) -> np.ndarray:
        """(batch, action_dim) actions of (batch, observation_dim) raw observations."""
        x = np.ascontiguousarray(obs, dtype=np.float64)
        return self.session.run(self._output, {self._input: x})[0]
