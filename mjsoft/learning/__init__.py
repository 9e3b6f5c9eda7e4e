"""Learning to control staged arms (001): the load-state classifier and the load models.

For the controllers, two objects, each loaded from a checkpoint by one function, on the CPU:

    from mjsoft.learning import load_checkpoint, ArmLoadModel

    clf = load_checkpoint("runs/classify-experiment1-XXXX/lstm")   # Classifier
    state = clf.classify(u, kappa)       # one calibration sweep of the base segment (Pa, 1/m,
                                         # 100 samples) -> "80-65-50" | "80-65-35" | "80-50-35"
    clf.probabilities(u, kappa)          # (3,), in the order of clf.classes

    m80 = load_checkpoint("runs/load-80")                     # LoadModel of one width (m80.width)
    u = m80.pressure("80-65-35", kappa)  # u = P_qs(kappa, t) + P_load(s, kappa) in Pa, vectorized
                                         # over kappa; load_state a name or an index into
                                         # m80.load_states; clipped to [0, rating]
    arm = ArmLoadModel(spec, [m80, m65, m50])                 # a whole arm's feed-forward
    arm.pressure("80-65-35", kappa_per_segment)               # (..., segments) -> u (..., segments)

Both run in numpy at call time (mjsoft.learning.inference): one sweep classified in about 2 ms,
one three-segment arm's feed-forward in tens of microseconds (benchmarks/bench_learning.py).

Modules: `networks` (Tables I-III as torch modules), `data` (datasets, normalization, input
checks), `training` (the one resumable training loop), `checkpoint` (safetensors), `classifier`,
`load_model`, `payload` (a sweep -> the tip payload's mass), `evaluate`, `metrics`, `plots`,
`inference`. Commands: `mjsoft train`, `mjsoft evaluate`, `mjsoft experiment classify|payload`.
See docs/learning.md.
"""

from mjsoft.learning.checkpoint import CheckpointError, load_checkpoint
from mjsoft.learning.classifier import Classifier, train_classifier
from mjsoft.learning.data import InputError, open_dataset
from mjsoft.learning.load_model import (
    ArmLoadModel,
    CurveFitLoadModel,
    LoadModel,
    NetworkLoadModel,
    SurfaceFitLoadModel,
    train_load_model,
)
from mjsoft.learning.training import TrainingOptions

__all__ = ["ArmLoadModel", "CheckpointError", "Classifier", "CurveFitLoadModel", "InputError", "LoadModel",
           "NetworkLoadModel", "SurfaceFitLoadModel", "TrainingOptions", "load_checkpoint", "open_dataset",
           "train_classifier", "train_load_model"]
