"""Environment implementations; import them from their versioned modules
(``pool_marl.eight_ball_v0``)."""
