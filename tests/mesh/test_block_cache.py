import numpy as np

from genie_inr.mesh.block_cache import BlockFeatureCache

NODES, DIM = 2, 2


def block_features(blocks: np.ndarray) -> np.ndarray:
    """Node n of block k has features (k, n + 1)."""
    H = np.empty((len(blocks), NODES, DIM), dtype=np.float32)
    H[..., 0] = blocks[:, None]
    H[..., 1] = np.arange(1, NODES + 1)
    return H


def block_nodes(blocks: np.ndarray) -> np.ndarray:
    return NODES * blocks[:, None] + np.arange(NODES)


def make_cache(capacity: int) -> tuple[BlockFeatureCache, list[list[int]]]:
    evaluated: list[list[int]] = []

    def evaluate(blocks: np.ndarray) -> np.ndarray:
        evaluated.append(blocks.tolist())
        return block_features(blocks)

    return BlockFeatureCache(10, NODES, DIM, capacity, evaluate, block_nodes), evaluated


def values_of(cache: BlockFeatureCache, blocks: list[int], theta, coords=None) -> np.ndarray:
    slots = cache.slots(np.array(blocks))
    assert (slots >= 0).all()
    return cache.slot_values(np.asarray(theta, dtype=np.float32), coords)[slots]


def test_cached_blocks_are_not_evaluated_again_and_give_their_own_values():
    cache, evaluated = make_cache(capacity=3)
    cached, overflow, n = cache.fetch(np.array([0, 1, 2]))
    assert cached.tolist() == [0, 1, 2] and len(overflow) == 0 and n == 3
    cached, overflow, n = cache.fetch(np.array([2, 0]))
    assert cached.tolist() == [2, 0] and n == 0
    assert evaluated == [[0, 1, 2]]
    assert len(cache) == 3 and cache.nbytes == 3 * NODES * DIM * 4
    # features . theta = k + 10 (n + 1) for node n of block k
    np.testing.assert_array_equal(values_of(cache, [1, 2], [1.0, 10.0]), [[11, 21], [12, 22]])
    np.testing.assert_array_equal(cache.slot_nodes(cache.slots(np.array([2]))), [[4, 5]])


def test_the_least_recently_used_block_is_evicted_and_its_slot_reused():
    cache, evaluated = make_cache(capacity=3)
    cache.fetch(np.array([0, 1, 2]))
    cache.fetch(np.array([0]))  # 0 is now the most recently used: 1 is the oldest
    slot_of_1 = int(cache.slots(np.array([1]))[0])
    cache.fetch(np.array([3]))
    assert cache.slots(np.array([1]))[0] == -1 and cache.slots(np.array([3]))[0] == slot_of_1
    assert (cache.slots(np.array([0, 2])) >= 0).all() and len(cache) == 3
    np.testing.assert_array_equal(values_of(cache, [3, 0], [1.0, 0.0]), [[3, 3], [0, 0]])
    np.testing.assert_array_equal(cache.slot_nodes(cache.slots(np.array([3]))), [[6, 7]])
    assert evaluated == [[0, 1, 2], [3]]


def test_needed_blocks_beyond_the_capacity_come_back_uncached_and_needed_ones_stay():
    cache, evaluated = make_cache(capacity=3)
    cache.fetch(np.array([0, 1]))
    cached, overflow, n = cache.fetch(np.array([4, 5, 6, 7]))
    assert cached.tolist() == [4, 5, 6] and overflow.tolist() == [7] and n == 4
    assert evaluated[-1] == [4, 5, 6] and len(cache) == 3  # 0 and 1 made room; 7 is left to the caller
    cached, overflow, n = cache.fetch(np.array([4, 5, 8]))  # 6 is the only block not needed: it goes
    assert cached.tolist() == [4, 5, 8] and len(overflow) == 0 and n == 1
    assert cache.slots(np.array([6]))[0] == -1


def test_projected_features_follow_blocks_inserted_after_the_basis():
    cache, _ = make_cache(capacity=4)
    cache.fetch(np.array([1, 2]))
    basis = np.array([[1.0], [0.5]], dtype=np.float32)  # one column: k + (n + 1) / 2
    cache.set_basis(basis)
    cache.fetch(np.array([3]))
    coords = np.array([2.0], dtype=np.float32)
    np.testing.assert_array_equal(values_of(cache, [1, 2, 3], [0.0, 0.0], coords), [[3, 4], [5, 6], [7, 8]])
    cache.set_basis(None)
    np.testing.assert_array_equal(values_of(cache, [3], [2.0, 1.0]), [[7, 8]])


def test_features_stay_on_the_host_by_default():
    cache = BlockFeatureCache(4, 1, 2, 4, lambda b: np.ones((len(b), 1, 2), dtype=np.float32), lambda b: b[:, None])
    cache.fetch(np.array([0, 3]))
    assert cache.device.type == "cpu"
    values = cache.slot_values(np.array([1.0, 2.0], dtype=np.float32), None)
    assert isinstance(values, np.ndarray) and values.dtype == np.float32
    np.testing.assert_array_equal(values[cache.slots(np.array([0, 3]))], [[3.0], [3.0]])
