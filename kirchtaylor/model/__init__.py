"""The model stage: rod parameters, stiffness profiles, the rod, and Hamilton's equations as
heyoka expressions. Nothing here holds integrator state; the engine compiles what
`equations` describes."""
