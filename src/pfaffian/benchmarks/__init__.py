"""Textbook benchmarks through the core: disk, sleigh, Kane & Levinson's cart, bicycle.

:func:`run_benchmarks` runs them and reports each one's agreement with its published or
closed-form values; ``pfaffian validate`` prints that report.
"""

from pfaffian.benchmarks.validate import BENCHMARKS, BenchmarkResult, run_benchmarks

__all__ = ["BENCHMARKS", "BenchmarkResult", "run_benchmarks"]
