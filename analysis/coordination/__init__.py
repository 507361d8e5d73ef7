"""Chapter 4: the Coordinated Movement controller (LSTM joint prediction).

:mod:`analysis.coordination.model` holds the network, the scalers and the saved model artefact
that the real-time controller (:mod:`analysis.realtime`) loads; :mod:`~analysis.coordination.training`
trains it (``fit_coordination_model``, the contract with Chapter 7) from rolling windows
(:mod:`~analysis.coordination.windows`). The experiments of section 4.2.7 are in
:mod:`~analysis.coordination.experiments`, :mod:`~analysis.coordination.chapter`,
:mod:`~analysis.coordination.search` (Ray Tune) and :mod:`~analysis.coordination.realmocap`;
see ``docs/coordination.md``.
"""
