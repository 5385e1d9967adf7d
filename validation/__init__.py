"""Validation scripts for kirchtaylor: physics against closed forms, the paper and peers.

Each module has ``main(quick: bool = False) -> int``, writes ``results/<name>.md`` and
``results/<name>.png`` (a quick run writes to a scratch directory instead, see
`validation._common.output_dir`) and returns non-zero when a check fails.
``python -m validation`` runs them all; ``python -m validation --quick`` the short variants.
"""

#: The scripts, in the order ``python -m validation`` runs them.
SCRIPTS = ("homogeneous_limit", "work_precision", "extreme_cases", "omega0_reading",
           "fli_maps", "lyapunov", "rod_geometry", "chart", "loci", "certify",
           "fault_injection", "sequences", "interrupts", "bvp", "bvp_tweezers", "bvp_snap",
           "bvp_stability", "bvp_paper")
