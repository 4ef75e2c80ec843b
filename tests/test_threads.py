"""The BLAS thread limit around ``analyze``: set inside, restored after, shared when nested."""

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

import foldsense as fs
from foldsense.threads import single_threaded_blas


def _blas_threads() -> set:
    return {info["num_threads"] for info in threadpool_info() if info["user_api"] == "blas"}


def test_single_threaded_inside_restored_after_nested_blocks():
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        with single_threaded_blas():
            assert _blas_threads() == {1}
            with single_threaded_blas():
                assert _blas_threads() == {1}
            assert _blas_threads() == {1}  # the outer block still holds the limit
        assert _blas_threads() == before


def test_analyze_restores_the_limit_even_when_it_raises(scene_one_fold):
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        fs.analyze(scene_one_fold.depth, n_folds=1, intrinsics=scene_one_fold.intrinsics)
        assert _blas_threads() == before
        try:
            fs.analyze(np.zeros((480, 640)))
        except fs.FoldsenseError:
            pass
        assert _blas_threads() == before
