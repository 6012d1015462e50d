"""The framework's statistics from Python: the same Student-t intervals the runner reports."""
import math


def test_summarize_gives_the_student_t_interval_with_n_minus_1_degrees_of_freedom(il):
    s = il.summarize([1.0, 2.0, 3.0])
    assert s["n"] == 3 and s["mean"] == 2.0
    half = 4.302652729911275 * 1.0 / math.sqrt(3)  # t(0.975, 2) * sample std / sqrt(n)
    assert abs((s["ci95_high"] - s["ci95_low"]) / 2 - half) < 1e-9


def test_summarize_past_nine_degrees_of_freedom_is_wider_than_the_normal_interval(il):
    xs = [float(i % 7) for i in range(12)]  # 11 dof: t = 2.201, not 1.96
    s = il.summarize(xs)
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
    assert abs((s["ci95_high"] - s["ci95_low"]) / 2 - 2.200985160082949 * sd / math.sqrt(len(xs))) < 1e-9


def test_welch_difference_of_two_samples(il):
    d = il.welch_difference([10.0, 11.0, 12.0], [1.0, 2.0, 3.0])
    assert d["diff"] == 9.0 and d["ci95_low"] < 9.0 < d["ci95_high"]
