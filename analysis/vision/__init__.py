"""Chapter 6: a terrain classifier on head-camera frames, trained on the unsupervised mode labels of Chapter 5.

The chapter is one call: :func:`run` (``params``: the validated ``vision`` section) returns a
:class:`~analysis.vision.chapter.VisionResult` with ``metrics()`` (``results/ch6/metrics.json``) and
``figures()``.

``labels`` puts the 5 Hz frames on the kinematics clock and tags them (cycle
labels, transition windows, manual labels); ``resnet`` is a torchvision-
compatible ResNet-18; ``backbones`` builds the pretrained and random backbones
and extracts frozen features; ``frames`` decodes and resizes the sampled
frames once (content-keyed cache); ``endtoend`` trains a whole network with its
validation curve and stopping rule; ``train`` fits the linear head on frozen
features; ``arms`` defines the three arms (fine-tuned, from scratch, frozen
features); ``sweep`` chooses their learning rates on the validation subject;
``evaluate`` holds accuracy, the switching rule and lead times; ``study`` holds
the chapter's steps (frame table, roles, the arms over seeds); ``chapter`` runs
it end to end; ``plots`` draws its figures; ``report`` builds the notebook's
sentences and test table from the metrics.

``run`` and ``VisionResult`` are imported on first use (they load torch and matplotlib).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .chapter import VisionResult, run

__all__ = ["VisionResult", "run"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import chapter

        return getattr(chapter, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
