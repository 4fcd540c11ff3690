"""python: long calls release the GIL, so two simulations in two threads overlap in time, and
the result does not depend on the thread count."""
import threading
import time

import numpy as np
import pytest

import hcsl

SCENE = "scenes/thesis/bw-two-planes-32.json"


@pytest.fixture(scope="module")
def scene(source_dir):
    """The thesis target at 64^3 (voxel 0.5 mm, the same planes) from 64 patterns: a
    simulation long enough (~0.5 s here) for two of them to overlap measurably."""
    document = hcsl.read_config(source_dir / SCENE)
    document["volume"]["voxels"] = [64, 64, 64]
    document["volume"]["voxel_size_mm"] = 0.5
    document["projector"]["stripes"] = 64
    document["projector"]["pattern_sets"][0]["patterns"] = 64
    return hcsl.load_scene(document)


def simulate_in_threads(scene, count=2):
    """Runs `count` simulations at once; per thread the library call's own interval (the
    timestamps taken inside it, on time.monotonic()'s clock) and the Python-side one."""
    barrier = threading.Barrier(count)
    results = [None] * count

    def work(i):
        barrier.wait()
        before = time.monotonic()
        simulation = hcsl.simulate(scene)
        after = time.monotonic()
        results[i] = (before, simulation, after)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return results


def test_two_simulations_in_threads_overlap_in_time(scene):
    # Without the GIL released the two library calls could only run one after the other: the
    # second would start after the first ended (overlap <= 0), whatever the machine's load.
    # Released, both threads enter the library within a few milliseconds of the barrier and each
    # call takes far longer than that. Three tries absorb a scheduler that parks a thread.
    overlaps = []
    for _ in range(3):
        results = simulate_in_threads(scene)
        for before, simulation, after in results:
            t = simulation.timings
            assert before <= t["native_start_s"] < t["native_end_s"] <= after
        starts = [r[1].timings["native_start_s"] for r in results]
        ends = [r[1].timings["native_end_s"] for r in results]
        overlap = min(ends) - max(starts)
        overlaps.append(overlap)
        shortest = min(e - s for s, e in zip(starts, ends))
        if overlap > 0.25 * shortest:
            break
    else:
        pytest.fail(f"simulations did not overlap: overlaps {overlaps} s")
    # Both threads computed the same frames (the simulation is deterministic).
    a, b = results[0][1], results[1][1]
    assert np.array_equal(a.frames.view(np.uint32), b.frames.view(np.uint32))


def test_result_does_not_depend_on_the_thread_count(scene):
    try:
        hcsl.set_threads(1)
        one = hcsl.simulate(scene)
        hcsl.set_threads(2)
        two = hcsl.simulate(scene)
    finally:
        hcsl.set_threads(0)
    assert np.array_equal(one.frames.view(np.uint32), two.frames.view(np.uint32))
    assert np.array_equal(one.dark_frames.view(np.uint32), two.dark_frames.view(np.uint32))
