"""Chapter 4: the Coordinated Movement controller (LSTM joint prediction).

:mod:`analysis.coordination.model` holds the network, the scalers and the saved model artefact
that the real-time controller (:mod:`analysis.realtime`) loads.
"""
