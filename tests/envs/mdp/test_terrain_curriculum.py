"""Terrain heights agree with MuJoCo's heightfield; difficulty grows by level; terrain levels move."""

import math

import mujoco
import numpy as np
import pytest
import torch

from envs.tasks import load_task
from envs.env_cfg import CurriculumCfg, TerrainCfg
from envs.mdp.curriculum import CurriculumManager
from envs.mdp.terrain import rough_terrain
from envs.scene import Scene
import robots

CFG = TerrainCfg(num_levels=4, num_tiles=2, tile_size=4.0)


def test_height_at_matches_mujoco_ray_casts():
    terrain = rough_terrain(CFG, seed=3)
    env_cfg = load_task("anymal_d_arm").env
    scene = Scene(env_cfg, robots.ANYMAL_D_ARM, terrain, torch.device("cpu"))
    model = scene.model
    data = mujoco.MjData(model)
    data.qpos[2] = 50.0  # the robot out of the way
    mujoco.mj_forward(model, data)
    rng = np.random.default_rng(0)
    xy = rng.uniform([0.3, 0.3], [4 * 4.0 - 0.3, 2 * 4.0 - 0.3], size=(200, 2))
    expected = terrain.height_at(torch.tensor(xy, dtype=torch.float32)).numpy()
    geomid = np.zeros(1, dtype=np.int32)
    for (x, y), h in zip(xy, expected):
        dist = mujoco.mj_ray(model, data, np.array([x, y, 10.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
        assert abs((10.0 - dist) - h) < 2e-3  # MuJoCo triangulates the cells; bilinear differs by < 2 mm


def test_levels_increase_in_difficulty():
    terrain = rough_terrain(CFG, seed=0)
    n = int(CFG.tile_size / CFG.resolution)
    h = terrain.heights
    spans, slopes = [], []
    for lvl in range(CFG.num_levels):
        tile = h[:n, lvl * n:(lvl + 1) * n]
        spans.append(float(tile.max() - tile.min()))
        slopes.append(float((tile[:, 1:] - tile[:, :-1]).abs().max() / CFG.resolution))
    assert spans[0] == 0.0  # level 0 is flat
    assert spans == sorted(spans) and spans[-1] > 0.05
    # the hill's steepest slope is tan(max_slope) at the hardest level; neighbouring 3x3 box means of
    # U(-b/2, b/2) share 6 of 9 cells, so the bumps add at most 6 (b / 2) / 9 = b / 3 per cell
    assert max(slopes) <= math.tan(CFG.max_slope) + CFG.max_bump_height / 3 / CFG.resolution + 1e-9
    hills = rough_terrain(TerrainCfg(num_levels=4, num_tiles=2, tile_size=4.0, max_bump_height=0.0), seed=0).heights
    hardest = hills[:n, 3 * n:4 * n]
    hill_slope = float((hardest[:, 1:] - hardest[:, :-1]).abs().max() / CFG.resolution)
    assert 0.97 * math.tan(CFG.max_slope) <= hill_slope <= math.tan(CFG.max_slope) + 1e-6
    # tiles join without steps: heights at tile borders are small
    border = h[:, n]
    assert border.abs().max() < CFG.max_bump_height


def test_a_fixed_level_is_every_rows_ground_with_the_envs_mid_grid():
    """fixed_level k: every tile has level k's difficulty. At the hardest level the hill at a tile's centre
    is +-A = +-2 R tan(max_slope) / pi (R half a tile), plus smoothed bumps of at most b / 2; level 0 is flat."""
    cfg = TerrainCfg(num_levels=5, num_tiles=3, fixed_level=4)
    terrain = rough_terrain(cfg, seed=1)
    amplitude = 2 * (0.5 * cfg.tile_size) * math.tan(cfg.max_slope) / math.pi  # 0.307 m for 8 m tiles, 0.12 rad
    centres = terrain.tile_centers[..., 2].abs()  # (levels, tiles): the ground at each tile's centre
    assert ((centres - amplitude).abs() <= 0.5 * cfg.max_bump_height + 1e-6).all()
    assert rough_terrain(TerrainCfg(num_levels=5, num_tiles=3, fixed_level=0), seed=1).heights.abs().max() == 0.0
    gen = torch.Generator().manual_seed(0)
    cur = CurriculumManager(CurriculumCfg(), cfg, 5, 3, 6, gen, torch.device("cpu"))
    assert cur.level.tolist() == [2] * 6 and not cur.terrain_active  # the middle row; no curriculum moves
    cur.update_terrain(torch.arange(6), torch.zeros(6), torch.ones(6, dtype=torch.bool))
    assert cur.level.tolist() == [2] * 6
    with pytest.raises(ValueError, match="fixed_level must be a level in 0..4"):
        TerrainCfg(num_levels=5, fixed_level=5)


def test_terrain_levels_move_with_tracking():
    gen = torch.Generator().manual_seed(0)
    cur = CurriculumManager(CurriculumCfg(), TerrainCfg(num_levels=3), 3, 2, 4, gen, torch.device("cpu"))
    cur.level[:] = torch.tensor([0, 1, 1, 2])
    ids = torch.arange(4)
    cur.update_terrain(ids, torch.tensor([0.05, 0.05, 0.3, 0.05]), torch.tensor([False, True, False, False]))
    assert cur.level[:3].tolist() == [1, 0, 0]
    assert 0 <= cur.level[3] < 3  # beyond the top level: a random level
    # a random level, not the top one kept: 60 envs promoted beyond level 2 land on each of 0, 1, 2 (a level
    # missed has probability 3 (2/3)^60 ~ 1e-10)
    many = CurriculumManager(CurriculumCfg(), TerrainCfg(num_levels=3), 3, 2, 60, gen, torch.device("cpu"))
    many.level[:] = 2
    many.update_terrain(torch.arange(60), torch.full((60,), 0.05), torch.zeros(60, dtype=torch.bool))
    assert sorted(set(many.level.tolist())) == [0, 1, 2]


def test_terrain_promotion_band_clamping_and_tile_resampling():
    """promote_error 0.1, demote_error 0.2: below 0.1 up, in [0.1, 0.2] stay, above 0.2 (or a fall) down; never
    below level 0; every env that finished an episode draws a new tile, the others keep theirs."""
    gen = torch.Generator().manual_seed(3)
    cur = CurriculumManager(CurriculumCfg(), TerrainCfg(num_levels=4, promote_error=0.1, demote_error=0.2), 4, 50,
                            7, gen, torch.device("cpu"))
    cur.level[:] = torch.tensor([1, 1, 1, 1, 0, 0, 2])
    tiles = cur.tile.clone()
    ids = torch.arange(6)  # env 6 did not finish
    cur.update_terrain(ids, torch.tensor([0.099, 0.1, 0.2, 0.201, 0.3, 0.05]),
                       torch.tensor([False, False, False, False, False, True]))
    assert cur.level.tolist() == [2, 1, 1, 0, 0, 0, 2]  # up, stay, stay, down, clamped at 0, fell at 0
    assert cur.tile[6] == tiles[6] and (cur.tile[:6] != tiles[:6]).any()  # 50 tiles: 6 same draws ~ 1e-10
    frozen = CurriculumManager(CurriculumCfg(), TerrainCfg(curriculum=False), 4, 5, 2, gen, torch.device("cpu"))
    before = frozen.level.clone()
    frozen.update_terrain(torch.arange(2), torch.zeros(2), torch.zeros(2, dtype=torch.bool))
    assert frozen.level.tolist() == before.tolist()  # curriculum off: nobody moves


def _ramp(start, iterations, final=0.40):
    cfg = CurriculumCfg(min_base_height_start=start, min_base_height_iterations=iterations)
    return CurriculumManager(cfg, TerrainCfg(), 1, 1, 2, torch.Generator().manual_seed(0), torch.device("cpu"), final)


def test_torso_height_termination_ramps_with_the_iteration():
    cur = _ramp(0.25, (100, 200))
    # h(i) = 0.25 + clamp((i - 100) / 100, 0, 1) * 0.15
    for iteration, expected in ((0, 0.25), (100, 0.25), (150, 0.325), (180, 0.37), (200, 0.40), (5000, 0.40)):
        cur.set_iteration(iteration)
        assert math.isclose(cur.min_base_height, expected, abs_tol=1e-12)
    assert math.isclose(cur.log()["curriculum/min_base_height"], 0.40)
    plain = _ramp(None, (0, 1))
    plain.set_iteration(0)
    assert plain.min_base_height == 0.40 and "curriculum/min_base_height" not in plain.log()


def test_torso_height_ramp_must_rise_and_loads_from_overrides():
    import pytest

    with pytest.raises(ValueError, match="must rise"):
        _ramp(0.25, (200, 200))
    cfg = load_task("anymal_d_arm_stand_cpu", ["env.curriculum.min_base_height_start=0.25",
                                               "env.curriculum.min_base_height_iterations=[500,900]"]).env
    assert cfg.curriculum.min_base_height_start == 0.25 and tuple(cfg.curriculum.min_base_height_iterations) == (500, 900)


def test_the_ramp_sets_the_height_termination_terms_parameter():
    """The stand recipe ramps min_height from 0.25 m to terminations.min_base_height = 0.40 m over iterations 200-500:
    h(350) = 0.25 + 0.5 * 0.15 = 0.325; the term's function sees it (a torso at 0.30 m falls at 350, not at 0)."""
    from types import SimpleNamespace

    from envs import LocoManipEnv

    env = LocoManipEnv(load_task("anymal_d_arm_stand_cpu", ["env.sim.num_envs=1"]).env)
    term = env.terminations.term("base_height")
    assert term.params == {"min_height": 0.25} and term.cfg.params["min_height"] == 0.40
    low = SimpleNamespace(robot=SimpleNamespace(base_height=torch.tensor([0.30])), scene=env.scene)
    assert not term.func(low, **term.params).item()
    env.set_iteration(350)
    assert math.isclose(term.params["min_height"], 0.325, abs_tol=1e-12) and term.func(low, **term.params).item()
    env.set_iteration(900)
    assert term.params == {"min_height": 0.40}
    with pytest.raises(ValueError, match="curriculum.min_base_height_start ramps: no term 'base_height'"):
        LocoManipEnv(load_task("anymal_d_arm_stand_cpu", ["env.sim.num_envs=1", "env.terminations.terms={}"]).env)


def test_terrain_levels_survive_a_checkpoint_only_into_a_curriculum_of_the_same_size():
    gen = torch.Generator().manual_seed(0)
    make = lambda n, cfg=TerrainCfg(num_levels=5): CurriculumManager(CurriculumCfg(), cfg, 5, 3, n, gen,  # noqa: E731
                                                                     torch.device("cpu"))
    trained = make(4)
    trained.level[:] = torch.tensor([4, 3, 0, 2])
    state = trained.state_dict()
    resumed = make(4)
    assert resumed.load_state_dict(state).startswith("terrain levels restored (mean 2.25")  # (4 + 3 + 0 + 2) / 4
    assert resumed.level.tolist() == [4, 3, 0, 2] and resumed.tile.tolist() == trained.tile.tolist()
    assert "the checkpoint has 4 envs, this run 6" in make(6).load_state_dict(state)
    evaluation = make(4, TerrainCfg(num_levels=5, curriculum=False))
    before = evaluation.level.clone()
    assert evaluation.load_state_dict(state) is None and evaluation.level.tolist() == before.tolist()
