"""Chapter 5: unsupervised labelling of locomotion modes from knee gait cycles.

``labels`` holds the hand-over contract with Chapter 6 (column names, reader,
writer); ``cycles`` segments trials and attaches manual labels; ``clustering``
runs HAC and k-medoids with the criteria for K; ``evaluation`` names clusters
and scores them; ``chapter`` runs it all; ``plots`` draws the figures.
"""
