"""The parameter schema of the ``vision`` section of ``params.yaml``.

Read by the Chapter 6 stage (``notebooks/06_vision.ipynb``).
Only this stage imports this module (``analysis.params.REGISTRY`` names it and
imports it when the section is validated), so editing it reruns only this stage.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from ..params_base import Section

__all__ = ["VisionParams"]


class VisionParams(Section):
    """Parameters of the vision stage (``notebooks/06_vision.ipynb``, Chapter 6).

    Attributes
    ----------
    source
        Interim source of the terrain cohort (its index gives the trials).
    video_root
        Head-camera recordings, ``<video_root>/<subject>/<activity>/<trial>/`` (relative: to the output root).
    sample_rate_hz
        Rate the world camera is sampled at (the dissertation: 5 Hz, about 5 frames per gait cycle).
    transition_window_s
        Frames this long before a change of the label are transition frames: left out of
        training and of the steady-state accuracy (the dissertation: about 3 s).
    test_subject, new_building_subject
        Subject roles; ``auto``: the last terrain subject is the one filmed in the held-out
        building, the one before it the unseen test subject (Chapter 5's rule).
    backbone
        ``auto`` (ResNet-18 when ``resnet18_weights`` is given, else EfficientNet-Lite0),
        ``resnet18`` or ``efficientnet_lite0``; the random-initialisation baseline uses the same.
    resnet18_weights
        A torchvision ``resnet18`` ImageNet ``state_dict`` file the user provides (null: none;
        nothing is downloaded).
    image_size
        Square input size in pixels (the dissertation: 224; smaller on the 2-core CPU).
    batch_size
        Frames per forward pass when extracting features and predicting.
    bn_calibration_frames
        The random-initialisation backbone's batch-norm statistics are set from this many
        training frames before its features are frozen (with the initial 0/1 statistics a
        random deep network's activations vanish).
    head_epochs, head_learning_rate, head_batch_size, head_weight_decay
        Training of the linear head on the frozen, cached features (Adam).
    balance_classes
        Weight the loss by inverse class frequency (80 %+ of frames are flat ground).
    finetune_epochs, finetune_learning_rate, scratch_learning_rate, finetune_batch_size
        Then unfreeze and train the whole network (SGD, momentum 0.9) for this many epochs
        (0: head only) at a low learning rate (pretrained) or ``scratch_learning_rate``
        (random initialisation).
    n_seeds, seed
        Seeds ``seed .. seed + n_seeds - 1``: random initialisation, head and minibatch order;
        the two arms are paired by seed in the t-tests.
    filter_frames
        Causal majority filter over this many frames before switches are detected.
    max_lead_s, max_lag_s
        Window around each actual transition searched for the vision switch.
    alpha
        Significance level of the paired t-tests.
    num_threads
        torch CPU threads.
    cache_features
        Cache frozen features under ``data/processed/vision_features`` (keyed by backbone,
        weights, image size, rate, video content and frame selection).
    example_frames
        Example frames per class in the figure.
    progress
        Show tqdm progress bars.
    """

    source: str = Field(min_length=1)
    video_root: str = Field(min_length=1)
    sample_rate_hz: float = Field(default=5.0, gt=0, le=60)
    transition_window_s: float = Field(default=3.0, ge=0, le=30)
    test_subject: str = Field(default="auto", min_length=1)
    new_building_subject: str = Field(default="auto", min_length=1)
    backbone: Literal["auto", "resnet18", "efficientnet_lite0"] = "auto"
    resnet18_weights: str | None = None
    image_size: int = Field(default=96, ge=32, le=512)
    batch_size: int = Field(default=64, ge=1, le=4096)
    bn_calibration_frames: int = Field(default=512, ge=2, le=100_000)
    head_epochs: int = Field(default=40, ge=1, le=10_000)
    head_learning_rate: float = Field(default=1e-3, gt=0, le=1)
    head_batch_size: int = Field(default=256, ge=1)
    head_weight_decay: float = Field(default=1e-4, ge=0)
    balance_classes: bool = True
    finetune_epochs: int = Field(default=0, ge=0, le=1000)
    finetune_learning_rate: float = Field(default=1e-4, gt=0, le=1)
    scratch_learning_rate: float = Field(default=1e-2, gt=0, le=1)
    finetune_batch_size: int = Field(default=32, ge=2)
    n_seeds: int = Field(default=3, ge=1, le=100)
    seed: int = Field(default=0, ge=0)
    filter_frames: int = Field(default=3, ge=1, le=100)
    max_lead_s: float = Field(default=6.0, gt=0)
    max_lag_s: float = Field(default=3.0, ge=0)
    alpha: float = Field(default=0.05, gt=0, lt=0.5)
    num_threads: int = Field(default=2, ge=1, le=256)
    cache_features: bool = True
    example_frames: int = Field(default=3, ge=1, le=10)
    progress: bool = False

    @model_validator(mode="after")
    def _check(self) -> VisionParams:
        if self.backbone == "resnet18" and not self.resnet18_weights:
            # the random arm alone would be meaningless: the pretrained arm needs the file
            raise ValueError(
                "backbone resnet18 needs resnet18_weights (a torchvision resnet18 .pth); use auto otherwise"
            )
        return self
