"""Counterfactuals of the swing: the control-affine split of the dynamics, the forward twist
counterfactual (the player's torques held, the club changed), the zero-torque and zero-velocity
counterfactuals and the drift-control ratio (docs/counterfactual.md)."""
