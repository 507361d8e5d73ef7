"""Chapter 6: a terrain classifier on head-camera frames, trained on the unsupervised mode labels of Chapter 5.

``labels`` puts the 5 Hz frames on the kinematics clock and tags them (cycle
labels, transition windows, manual labels); ``resnet`` is a torchvision-
compatible ResNet-18; ``backbones`` builds the pretrained and random backbones
and extracts frozen features; ``train`` fits the head and fine-tunes;
``evaluate`` holds accuracy, the switching rule and lead times; ``study`` runs
the chapter end to end; ``plots`` draws its figures.
"""
