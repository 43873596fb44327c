"""Throughput: many robots per compiled call.

`simulate_many` (`agro_mj.batch.runner`) runs many described runs, a pass of each of them in
one compiled parallel call (`agro_mj.batch.kernels`, numba ``prange`` over robots, each with its
own ``MjData`` or analytic state); ``agro-mj sweep --batch N`` and the vectorised Gymnasium
environment (`agro_mj.gym.vector`) are built on it.
"""

from agro_mj.batch.threading_layer import prefer_tbb

prefer_tbb()  # before any parallel call: fork-safe, TBB where installed (agro_mj.batch.threading_layer)

from agro_mj.batch.runner import check_threads, max_threads, simulate_many  # noqa: E402

__all__ = ["check_threads", "max_threads", "simulate_many"]
