"""The evaluator plays the CLI's games bit for bit; genomes, worlds and configs in and out."""

import json

import numpy as np
import pytest

import ctf_evo
from ctf_evo import Config, Evaluator, Genome, World

# the CLI contract's pinned game (tests/common/mod.rs): ctf play --world 06 --red kb --green random:3
# --games 20 --seed 11 gives this state hash on every backend
PINNED_STATE_HASH = "3e4802e2ca7372ce"

OUTCOME = {"red": 1, "green": 2, "draw": 3}


def test_the_pinned_game_has_the_pinned_hash():
    r = ctf_evo.play("06", "kb", "random:3", games=20, seed=11)
    assert r["state_hash"] == PINNED_STATE_HASH
    assert r["outcome"].shape == (20,) and r["outcome"].dtype == np.uint8
    assert r["distance"].shape == (20, 2) and r["stuck"].dtype == bool


def test_results_equal_the_clis(ctf_play):
    cli = ctf_play("--world", "04", "--red", "random:5", "--green", "kb", "--games", "12", "--seed", "3")
    r = ctf_evo.play("04", "random:5", "kb", games=12, seed=3)
    assert r["state_hash"] == cli["state_hash"]
    for i, g in enumerate(cli["results"]):
        assert r["outcome"][i] == OUTCOME[g["outcome"]]
        assert r["steps"][i] == g["steps"]
        assert r["capture_step"][i] == (g["capture_step"] or 0)
        for t, team in enumerate(("red", "green")):
            assert r["distance"][i, t] == g[team]["best_distance"]
            assert r["approach"][i, t] == g[team]["approach"]
            assert r["stuck"][i, t] == g[team]["stuck"]
            assert r["saturated"][i, t] == g[team]["saturated"]


def test_seeds_and_per_game_controllers():
    ev = Evaluator(threads=2)
    seeds = ctf_evo.start_seeds(11, 20)
    assert seeds.dtype == np.uint64
    by_seeds = ev.play(World("06"), "kb", "random:3", seeds=seeds)
    assert by_seeds["state_hash"] == PINNED_STATE_HASH
    # one controller per game: the same genome given as objects plays the same games
    g = Genome.random(3)
    listed = ev.play(World("06"), ["kb"] * 20, [g] * 20, seeds=seeds)
    assert listed["state_hash"] == PINNED_STATE_HASH
    # a mixed list: game i's result depends only on game i's controllers
    mixed = ev.play(World("06"), ["kb", "idle"] * 10, g, seeds=seeds)
    idle_games = ev.play(World("06"), "idle", g, seeds=seeds[1::2].copy())
    np.testing.assert_array_equal(mixed["outcome"][1::2], idle_games["outcome"])
    np.testing.assert_array_equal(mixed["outcome"][0::2], by_seeds["outcome"][0::2])


def test_thread_counts_do_not_change_results():
    a = Evaluator(threads=1).play(World("07"), "kb", "random:9", games=16, seed=2)
    b = Evaluator(threads=3).play(World("07"), "kb", "random:9", games=16, seed=2)
    assert a["state_hash"] == b["state_hash"]
    assert "cpu" in a["backend"]


def test_genome_round_trips(tmp_path):
    g = Genome.random(7)
    s, t, w = g.arrays()
    assert len(s) == len(g) and s.dtype == np.int64 and w.dtype == np.float64
    h = Genome.from_arrays(g.hidden, s, t, w)
    assert h.to_json() == g.to_json()
    path = tmp_path / "g.json"
    g.save(path)
    assert Genome.load(path).to_json() == g.to_json()
    assert Genome.from_json(g.to_json()).to_json() == g.to_json()
    # a genome from arrays plays as the same genome loaded from its file
    seeds = ctf_evo.start_seeds(4, 6)
    ev = Evaluator()
    assert ev.play(World("05"), h, "kb", seeds=seeds)["state_hash"] == ev.play(World("05"), str(path), "kb", seeds=seeds)["state_hash"]


def test_weights_are_rounded_to_q12():
    g = Genome.from_arrays(0, np.array([0, 150]), np.array([151, 152]), np.array([0.3, -1.0 / 3]))
    _, _, w = g.arrays()
    np.testing.assert_array_equal(w * ctf_evo.Q_ONE, np.round(np.array([0.3, -1.0 / 3]) * 4096))


def test_the_role_input_is_the_node_after_the_outputs():
    # bias 0.5 and role 0.5 to both motors: with teams of three, rank 0 (role -1) stands still
    g = Genome.from_arrays(0, np.array([150, 150, 153, 153]), np.array([151, 152, 151, 152]), np.full(4, 0.5))
    assert g.role == 153
    assert '"version": 2' in g.to_json()
    with pytest.raises(ValueError, match="unknown source node 154"):
        Genome.from_arrays(0, np.array([154]), np.array([151]), np.array([0.5]))
    two = Genome.from_arrays(2, np.array([155]), np.array([151]), np.array([0.5]))
    assert two.role == 155


@pytest.mark.parametrize(
    "args, message",
    [
        ((1, [0, 1], [151], [0.5]), "one length"),
        ((0, [0], [151], [9.0]), "weight 9"),
        ((0, [0], [151], [np.nan]), "weight NaN"),
        ((0, [-1], [151], [0.5]), "source node -1 is negative"),
        ((0, [0], [999], [0.5]), "999"),
    ],
)
def test_bad_genome_arrays_are_refused(args, message):
    hidden, s, t, w = args
    with pytest.raises(ValueError, match=message):
        Genome.from_arrays(hidden, np.array(s, dtype=np.int64), np.array(t, dtype=np.int64), np.array(w, dtype=np.float64))


def test_bad_files_and_names_are_refused_naming_them(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"hidden": 0, "connections": [')
    with pytest.raises(ValueError, match="bad.json"):
        Genome.load(bad)
    with pytest.raises(ValueError, match="unknown controller"):
        ctf_evo.play("06", "kb", "nobody", games=2)
    with pytest.raises(ValueError, match="unknown world"):
        World("no-such-world")
    broken = tmp_path / "w.txt"
    broken.write_text("####\n#..#\n")
    with pytest.raises(ValueError, match="w.txt"):
        World(str(broken))
    cfg = tmp_path / "c.toml"
    cfg.write_text("[game]\nteam_size = 99\n")
    with pytest.raises(ValueError, match="c.toml.*team_size"):
        Config(cfg)
    with pytest.raises(ValueError, match="team_size"):
        Config(team_size=0)
    ev = Evaluator()
    with pytest.raises(ValueError, match="seeds or games, not both"):
        ev.play(World("06"), "kb", "kb", seeds=np.array([1], dtype=np.uint64), games=1)
    with pytest.raises(ValueError, match="2 controllers for 3 games"):
        ev.play(World("06"), ["kb", "kb"], "kb", games=3)
    with pytest.raises(ValueError, match="unknown backend"):
        Evaluator("tpu")


def test_config_from_toml_and_replace(tmp_path):
    c = Config(team_size=2, max_steps=300)
    assert (c.team_size, c.max_steps) == (2, 300)
    path = tmp_path / "c.toml"
    path.write_text(c.to_toml())
    d = Config(path).replace(max_steps=50)
    assert (d.team_size, d.max_steps) == (2, 50)
    r = Evaluator(config=d).play(World("01"), "idle", "idle", games=3)
    np.testing.assert_array_equal(r["steps"], [50, 50, 50])
    np.testing.assert_array_equal(r["outcome"], [3, 3, 3])


def test_kb_on_readings_matches_both_encodings():
    rng = np.random.default_rng(0)
    q = rng.integers(0, 4097, size=(5, 3, 150), dtype=np.int32)
    a = ctf_evo.kb(q)
    b = ctf_evo.kb((q / 4096).astype(np.float32))
    assert a.shape == (5, 3, 2) and a.dtype == np.float32
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a) <= 1)
    with pytest.raises(ValueError, match="last axis must be 150"):
        ctf_evo.kb(np.zeros((2, 149), np.float32))
    with pytest.raises(ValueError, match="outside"):
        ctf_evo.kb(np.full((150,), 2.0, np.float32))


def test_world_text_and_json_are_readable():
    w = World("eval-maze")
    assert w.name == "eval-maze" and w.width > 0 and w.height > 0
    assert len(w.to_text().splitlines()) >= w.height
    assert json.loads(Genome.random(1).to_json())


def test_the_gpu_backend_plays_the_same_games():
    # any adapter counts (lavapipe in CI); with CTF_REQUIRE_GPU=1 a missing one fails instead of skipping
    import os

    try:
        ev = Evaluator("gpu")
    except ValueError as e:
        if os.environ.get("CTF_REQUIRE_GPU") == "1":
            raise
        pytest.skip(f"no GPU adapter: {e}")
    assert ev.backend_name.startswith("gpu: ")
    r = ev.play(World("06"), "kb", "random:3", games=20, seed=11)
    assert r["state_hash"] == PINNED_STATE_HASH and r["backend"] == ev.backend_name
    g = Genome.random(12)
    seeds = ctf_evo.start_seeds(5, 40)
    cfg = ctf_evo.Config(team_size=2, max_steps=300)
    want = Evaluator(config=cfg).play(World("07"), g, "kb", seeds=seeds)
    got = Evaluator("gpu", config=cfg).play(World("07"), g, "kb", seeds=seeds)
    for k in ("state_hash", "outcome", "steps", "distance", "stuck", "saturated"):
        np.testing.assert_array_equal(got[k], want[k])


def test_mode1_is_the_bimodal_fitness_first_mode():
    # F_dist − s·[stuck] − m·[saturated], F_dist = −(α_d/D)·max(0, D − distance), defaults α_d = 1,
    # s = m = 0.5; D is the world's minimal competence distance, the same for every game of a world
    r = ctf_evo.play("07", "random:4", "idle", games=30, seed=2)
    m = r["mode1"]
    assert m.shape == (30, 2) and np.all(m <= 0) and np.all(m >= -2)
    penalties = 0.5 * r["stuck"] + 0.5 * r["saturated"]
    f_dist = m + penalties
    far = f_dist == 0
    assert np.all(f_dist <= 0)
    # below D, F_dist = distance / D − 1: every such game gives the same D, and no game at or above it
    still = r["distance"] == 0
    np.testing.assert_array_equal(f_dist[still], -1.0)
    below = ~far & ~still
    assert below.sum() >= 5 and still[:, 1].all()
    d = r["distance"][below] / (f_dist[below] + 1)
    np.testing.assert_allclose(d, d[0], rtol=1e-9)
    assert np.all(r["distance"][far] >= d[0] - 1e-9)


def test_the_oracle_is_a_controller_name():
    # the map-aware ceiling (docs/GAME.md): it captures in nearly every game against an idle team, and a
    # name it is not is a ValueError that lists it
    r = ctf_evo.play("04", "oracle", "idle", games=20, seed=1)
    assert (r["outcome"] == 1).sum() >= 18
    with pytest.raises(ValueError, match="oracle"):
        ctf_evo.play("04", "orakel", "idle", games=2)
