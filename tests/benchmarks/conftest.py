"""The benchmarks set torch's and BLAS's thread counts for the whole process: each test puts them back."""
import pytest
import torch


@pytest.fixture(autouse=True)
def restore_thread_counts():
    from threadpoolctl import threadpool_info, threadpool_limits

    torch_threads = torch.get_num_threads()
    blas = {lib["user_api"]: lib["num_threads"] for lib in threadpool_info()}
    yield
    torch.set_num_threads(torch_threads)
    for api, n in blas.items():
        threadpool_limits(limits=n, user_api=api)
