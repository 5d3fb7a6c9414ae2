"""Training in the arena (the top layer: it uses evaluation, agents and pool_marl).

- :mod:`training.learned`: a trained network as a plug-in player (numpy only), and its
  checkpoint directory (``agents.make("path/to/checkpoint")``).
- :mod:`training.selfplay`: the self-play loop: a population of snapshots, opponent
  sampling (latest, uniform, prioritised fictitious self-play), an ``evaluation`` league
  grown by one generation at a time, Bradley-Terry ratings over generations.
- :mod:`training.ppo` (``uv sync --extra rl``): PPO from skrl (JAX) on the adapters;
  ``python -m training.ppo`` trains the shipped potting player, ``python -m
  training.measure`` measures it.
- :mod:`training.config`: :class:`~training.config.TrainConfig`, the one configuration
  of a run for both commands (its options, ``config.json``, resuming).
- :mod:`training.eventlog`: the run log, scalars in TensorBoard's event format.
- :mod:`training.seeds`: ``--seeds`` runs and their learning curves with a band.
- :mod:`training.collector`: an asynchronous collector (workers step at their own pace).
"""
