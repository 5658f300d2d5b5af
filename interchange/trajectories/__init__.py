"""Delivery trajectories beyond the wire format: the generalised coordinates a trajectory
carries (:mod:`~interchange.trajectories.coordinates`), and playback in another engine
(:mod:`~interchange.trajectories.replay`)."""
