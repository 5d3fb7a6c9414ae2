"""The compiled shot: pooltool 0.6.0's default physics, event loop and resolvers in numba."""
