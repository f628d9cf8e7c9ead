"""A campaign's statistics on data whose answers are known: numpy's moments and percentiles, the
95 % band of a uniform sample, inf (never settled) kept out of the moments but failing a criterion,
the Clopper-Pearson interval's closed form, and Spearman's rank correlation of exact relations."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from spacecraft_sim.campaign.quantities import paper_value
from spacecraft_sim.campaign.results import numeric_parameter
from spacecraft_sim.campaign.spec import Criterion
from spacecraft_sim.campaign.summary import fraction, stats


def test_moments_and_percentiles_are_numpys():
    rng = np.random.default_rng(5)
    x = rng.normal(3.0, 2.0, 501)
    s = stats("x", x)
    assert s.n == 501 and s.n_inf == 0
    assert s.mean == np.mean(x) and s.std == np.std(x, ddof=1)
    assert (s.p2_5, s.p50, s.p97_5) == tuple(np.percentile(x, [2.5, 50, 97.5]))
    assert (s.lo, s.hi) == (x.min(), x.max())


def test_the_95_percent_band_of_a_uniform_sample_is_its_2_5_to_97_5_percent_points():
    """U(0, 1), 40 000 samples: the band's ends within 4 standard errors of 0.025 and 0.975."""
    n = 40_000
    x = np.random.default_rng(9).uniform(0.0, 1.0, n)
    s = stats("u", x, paper=0.5)
    se = math.sqrt(0.025 * 0.975 / n)
    assert abs(s.p2_5 - 0.025) < 4 * se and abs(s.p97_5 - 0.975) < 4 * se
    assert s.inside is True
    assert stats("u", x, paper=0.99).inside is False
    assert stats("u", x).inside is None  # no paper value


def test_inf_is_counted_apart_and_fails_a_criterion_nan_too():
    x = np.array([100.0, 200.0, 300.0, math.inf, math.inf, math.nan])
    s = stats("settling_time", x)
    assert s.n == 3 and s.n_inf == 2 and s.mean == 200.0 and s.std == 100.0
    f = fraction("settles", Criterion("settling_time", max=250.0), x)
    assert (f.k, f.n) == (2, 6)
    f_min = fraction("late", Criterion("settling_time", min=250.0), x)
    assert f_min.k == 3  # 300 and the two inf; NaN meets nothing


def test_the_fraction_interval_is_clopper_pearsons():
    """0 of 10: the upper end is 1 - 0.025**(1/10); 10 of 10: the lower end is 0.025**(1/10)."""
    c = Criterion("q", max=0.0)
    none = fraction("c", c, np.ones(10))
    assert none.value == 0.0 and none.ci[0] == 0.0
    assert none.ci[1] == pytest.approx(1 - 0.025 ** 0.1, rel=1e-9)
    allf = fraction("c", c, np.zeros(10))
    assert allf.ci[0] == pytest.approx(0.025 ** 0.1, rel=1e-9) and allf.ci[1] == 1.0


def test_spearman_ranks_an_exact_monotone_relation_as_one_and_texts_get_codes():
    from spacecraft_sim.campaign.summary import sensitivity

    class P:
        def __init__(self, name):
            self.name = name

    class S:
        parameters = (P("a"), P("b"), P("c"))

    a = np.linspace(0, 1, 50)
    df = pd.DataFrame({"a": a, "b": np.cos(7 * a), "c": ["x", "y"] * 25, "q": np.exp(a), "r": -a ** 3})
    rho = sensitivity(df, S, ["q", "r"])
    assert rho["q"]["a"] == pytest.approx(1.0) and rho["r"]["a"] == pytest.approx(-1.0)
    assert abs(rho["q"]["c"]) < 0.2  # alternating options carry no trend
    assert list(numeric_parameter(pd.Series(["x", "y", "x"]))) == [0.0, 1.0, 0.0]


def test_table2_quantities_know_the_papers_printed_entries():
    assert paper_value("eddy_current.d_theta.45min") == -3473.9
    assert paper_value("solar_pressure.d_phi.45min") == 73.5
    assert paper_value("sum_1_5.d_phi.5min") == 17.9
    assert math.isnan(paper_value("eddy_current.d_theta.1min"))  # the paper has 5-min marks only
