"""Cone half-angle identified from Table 4.2 and the fit's residuals."""

import numpy as np

from synchrofem.identify import identify_cone_angle, model_times, table_4_2


def test_identification_is_a_least_squares_minimum():
    fit = identify_cone_angle()
    data = table_4_2()
    ssr = lambda a: np.sum(np.log(model_times(a, data, [0.037], False) / data["sync_time_s"]) ** 2)  # noqa: E731
    a = fit.half_angle_rad
    assert ssr(a) <= ssr(a * 1.001) and ssr(a) <= ssr(a * 0.999)


def test_table_4_2_agreement_and_its_outliers():
    fit = identify_cone_angle()
    # 43 of 45 runs agree within 10 %; runs 25 and 29 (std order) disagree strongly: their t_s
    # are not consistent with t_s ~ I of their neighbours (see docs/analytic.md)
    assert fit.median_abs_error < 0.05
    bad = [s for s, _ in fit.outliers(threshold=0.10)]
    assert bad == [25, 29]


def test_drag_on_the_slip_is_not_supported_by_the_data():
    with_drag = identify_cone_angle(drag_acts=True)
    without = identify_cone_angle(drag_acts=False)
    assert with_drag.ssr > 5 * without.ssr
