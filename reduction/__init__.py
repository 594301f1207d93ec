"""From the plate to the discrete ring, a priori: the bridge between ``fem`` and ``reduced``.

* ``parameters``: the discrete trimer's ω, k, δ, ε, α of a plate, and of the plate a run
  configuration describes (``plate_of_run``, ``run_singlets``, ``run_internal_resonance``);
* ``internal_resonance``: the A1 singlets near 3ω1 (the extended model's inputs);
* ``starts``: the a-priori discrete trimer of a modal model, its averaged fixed point as a
  chiral start, the paper's rule along δ′;
* ``resonance_factor``: the plate's own 1:3 resonance factor;
* ``prediction``: the extended prediction (the rule on a fit times that factor).

It imports ``fem``, ``reduced`` and ``fitting``; none of them imports it.
"""
