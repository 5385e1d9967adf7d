"""The engine: heyoka plumbing only, under every verb.

* `fp`: the floating-point types (double, long double, real128, real);
* `compiled`: what is integrated (`Spec`), the compile cache, per-thread integrators and
  `checkout`, the strobe-event recorders;
* `runner`: the one chunk runner (scalar and SIMD batch, the failing-lane redo, step
  accounting, thread fan-out, step budgets, progress);
* `options`: the integration options every verb shares.
"""
