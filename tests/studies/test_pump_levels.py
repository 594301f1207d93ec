"""The pump levels of ``reproduce --device`` (studies/pump_levels.py): the paper's δ′ where
0.1 is well above a device's threshold, the paper's multiples of the threshold below."""
import pytest

from studies.pump_levels import NEAR, PAPER_MULTIPLE, discrete_threshold, pump_levels
from studies.report import _levels


def test_the_paper_multiple_is_the_paper_trimers():
    """0.1 over the trimer's a-priori threshold 2ωε/δ_per (coarse: within 2 % of `paper`)."""
    from reduction.parameters import discrete_parameters, plate_of_run

    th = discrete_threshold(discrete_parameters(plate_of_run({"mesh": "coarse"})))
    assert 0.1 / th == pytest.approx(PAPER_MULTIPLE, rel=0.05)


def test_above_twice_the_threshold_the_paper_levels_stay():
    p = pump_levels(0.1 / NEAR)
    assert (p.delta_prime_from, p.delta_prime_to, p.rule) == (0.1, 0.2, "paper")
    assert "are kept" in _levels(p.to_dict())


def test_below_it_the_runs_are_at_the_papers_multiples_of_the_threshold():
    p = pump_levels(0.0625)          # a trimer at Q = 40
    assert p.rule == "threshold multiple" and p.delta_prime_from == 0.25 and p.delta_prime_to == 0.5
    assert pump_levels(0.1 / NEAR * 1.01).rule == "threshold multiple"
    assert "below 2 × this device's a-priori threshold" in _levels(p.to_dict())


def test_a_threshold_too_high_for_the_workflow_is_refused():
    with pytest.raises(ValueError, match="reach δ′ = 1"):
        pump_levels(0.13)
