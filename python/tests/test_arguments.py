"""Bad arguments get Python's conventions: ValueError naming the argument, MemoryError for a request
the machine cannot hold (never an abort), and a namespace that shows only the API."""

import pytest

import ctf_evo
from ctf_evo import Evaluator, Genome, VecGames, World


@pytest.mark.parametrize("seed", [-1, 2**64, -(2**70)])
def test_negative_or_oversized_seeds_are_value_errors_naming_the_seed(seed):
    with pytest.raises(ValueError, match="seed must be a whole number"):
        ctf_evo.play("07", "kb", "kb", games=2, seed=seed)
    with pytest.raises(ValueError, match="seed must be a whole number"):
        Genome.random(seed)
    with pytest.raises(ValueError, match="seed must be a whole number"):
        ctf_evo.start_seeds(seed, 3)
    with pytest.raises(ValueError, match="seed must be a whole number"):
        VecGames(World("07"), "python", "kb", 2, seed=seed)


def test_negative_counts_are_value_errors_naming_the_count():
    with pytest.raises(ValueError, match="games must be a whole number"):
        Evaluator("cpu").play(World("07"), "kb", "kb", games=-3)
    with pytest.raises(ValueError, match="games must be a whole number"):
        VecGames(World("07"), "python", "kb", -1)
    with pytest.raises(ValueError, match="num_envs must be a whole number"):
        ctf_evo.CtfVectorEnv(-1, "07")
    with pytest.raises(TypeError, match="seed must be an int"):
        Genome.random("seven")


def test_requests_too_large_for_the_machine_are_memory_errors_not_aborts():
    with pytest.raises(MemoryError, match=r"games = 4000000000 would need .* GB of memory"):
        ctf_evo.play("06", "kb", "kb", games=4_000_000_000)
    with pytest.raises(MemoryError, match="games = 1000000000"):
        ctf_evo.CtfVectorEnv(10**9, "07")
    with pytest.raises(MemoryError):
        ctf_evo.start_seeds(1, 10**15)
    # and the interpreter goes on: a small request still plays
    assert ctf_evo.play("06", "kb", "kb", games=2)["outcome"].shape == (2,)


def test_the_namespace_shows_only_the_api():
    assert dir(ctf_evo) == sorted(ctf_evo.__all__)
    for name in ("np", "Any", "Optional", "Sequence", "Union", "annotations"):
        assert name not in dir(ctf_evo)
    for name in ctf_evo.__all__:
        assert hasattr(ctf_evo, name), name


def test_state_hash_is_the_clis_hexadecimal_string():
    r = ctf_evo.play("06", "kb", "random:3", games=20, seed=11)
    assert isinstance(r["state_hash"], str) and len(r["state_hash"]) == 16
    int(r["state_hash"], 16)
    env = ctf_evo.CtfVectorEnv(2, "07")
    env.reset(seed=3)
    assert isinstance(env.state_hash(), str) and len(env.state_hash()) == 16
