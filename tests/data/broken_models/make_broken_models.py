"""Writes the tiny ONNX models of the classifier's fault tests (needs the onnx package).

Each takes the shipped models' inputs, ``image`` (N, 1, 32, 32) and ``qpt`` (N, 1),
and returns what a broken export might: a (1, 2) constant, NaN, logits, or one
column; or takes what the seeder does not feed (issue 28): float64 windows, a q/pT
of rank 3, an input more. Rerun after changing it: ``python tests/data/broken_models/make_broken_models.py``.
"""

from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

HERE = Path(__file__).resolve().parent


GOOD_INPUTS = (("image", TensorProto.FLOAT, ["N", 1, 32, 32]), ("qpt", TensorProto.FLOAT, ["N", 1]))


def _model(name, nodes, initializers, out_shape, inputs=GOOD_INPUTS, int_initializers=None):
    graph = helper.make_graph(
        nodes, name,
        [helper.make_tensor_value_info(*i) for i in inputs],
        [helper.make_tensor_value_info("probability", TensorProto.FLOAT, out_shape)],
        [numpy_helper.from_array(np.asarray(v, np.float32), k) for k, v in initializers.items()]
        + [numpy_helper.from_array(np.asarray(v, np.int64), k) for k, v in (int_initializers or {}).items()],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, HERE / f"{name}.onnx")


def _two_columns(name, fake, true, inputs=GOOD_INPUTS):
    """(N, 2) from qpt * 0 + constants."""
    _model(name, [
        helper.make_node("Mul", ["qpt", "zero"], ["z"]),
        helper.make_node("Add", ["z", "a"], ["c0"]),
        helper.make_node("Add", ["z", "b"], ["c1"]),
        helper.make_node("Concat", ["c0", "c1"], ["probability"], axis=1),
    ], {"zero": [0.0], "a": [fake], "b": [true]}, ["N", 2], inputs)


def main():
    _model("constant_1x2", [helper.make_node("Identity", ["p"], ["probability"])],
           {"p": [[0.2, 0.8]]}, [1, 2])
    _two_columns("nan_output", np.nan, np.nan)
    _two_columns("logits", -3.0, 5.0)
    _model("one_column", [
        helper.make_node("Mul", ["qpt", "zero"], ["z"]),
        helper.make_node("Add", ["z", "a"], ["probability"]),
    ], {"zero": [0.0], "a": [0.9]}, ["N", 1])
    _two_columns("good", 0.25, 0.75)
    _two_columns("float64_image", 0.25, 0.75,
                 (("image", TensorProto.DOUBLE, ["N", 1, 32, 32]), GOOD_INPUTS[1]))
    # q/pT (N, 1, 1): Mul and Add broadcast it, Concat then gives (N, 1, 2)
    _two_columns("qpt_rank3", 0.25, 0.75, (GOOD_INPUTS[0], ("qpt", TensorProto.FLOAT, ["N", 1, 1])))
    _two_columns("extra_input", 0.25, 0.75, (*GOOD_INPUTS, ("mask", TensorProto.FLOAT, ["N", 1])))
    # 0.5 + sqrt(-sum of the window): (0.5, 0.5) for the empty windows of the start-up
    # check, NaN for any window with a hit: the per-event check's case
    _model("nan_on_hits", [
        helper.make_node("ReduceSum", ["image", "axes"], ["s"], keepdims=1),
        helper.make_node("Reshape", ["s", "column"], ["s2"]),
        helper.make_node("Neg", ["s2"], ["m"]),
        helper.make_node("Sqrt", ["m"], ["r"]),
        helper.make_node("Add", ["r", "half"], ["c"]),
        helper.make_node("Concat", ["c", "c"], ["probability"], axis=1),
    ], {"half": [0.5]}, ["N", 2], int_initializers={"axes": [1, 2, 3], "column": [-1, 1]})


if __name__ == "__main__":
    main()
