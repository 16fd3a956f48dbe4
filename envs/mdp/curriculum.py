"""The curriculum manager (docs/design.md, "Curriculum"): owns every schedule that depends on training
progress.

Command frame of the EE commands, per env:
    base        always B
    control     always C
    mixture     C for a fraction of the envs, drawn per episode at reset
    curriculum  B until learning iteration ``switch_iteration``, then C for every env
Terrain levels (rough terrain with ``terrain.curriculum``), at each reset: an env whose mean base-velocity
tracking error over the episode was below ``promote_error`` moves one level up, one above
``demote_error`` or that fell moves one down; an env above the top level goes to a random level.
Torso-height termination (with ``min_base_height_start``): h_min(i) = h_0 + clamp((i - i_0) / (i_1 - i_0), 0, 1)
(h_final - h_0), so a policy may first learn to reach with a low torso and then has to stand tall; the env sets
it as the min_height of the termination term base_height (h_final: ``terminations.min_base_height``).
Rewards (``reward_changes``): from its iteration on, a change sets a term's weight and/or parameters (e.g. a
kernel that sharpens, a term switched on); ``active_reward_changes`` lists those in force, in iteration order,
for the reward manager; ``command_changes`` likewise set command settings (``active_command_changes``, for the
command manager). The runner reports the learning iteration with ``set_iteration`` once per iteration.
"""

from __future__ import annotations

import torch

from ..env_cfg import CurriculumCfg, TerminationsCfg, TerrainCfg


class CurriculumManager:
    def __init__(self, cfg: CurriculumCfg, terrain_cfg: TerrainCfg, num_levels: int, num_tiles: int,
                 num_envs: int, gen: torch.Generator, device: torch.device,
                 final_min_base_height: float = TerminationsCfg.min_base_height):
        self.cfg, self.terrain_cfg, self.gen, self.device = cfg, terrain_cfg, gen, device
        self.final_min_base_height = final_min_base_height  # terminations.min_base_height [m]
        first, last = cfg.min_base_height_iterations
        if last <= first:
            raise ValueError(f"curriculum.min_base_height_iterations must rise, got {cfg.min_base_height_iterations}")
        self.iteration = 0
        self.num_levels, self.num_tiles = num_levels, num_tiles
        self.use_control_frame = torch.zeros(num_envs, dtype=torch.bool, device=device)
        max_init = min(terrain_cfg.init_max_level, num_levels - 1)
        self.level = torch.randint(0, max_init + 1, (num_envs,), generator=gen, device=device)
        if terrain_cfg.fixed_level is not None:  # every row is the same ground: spawn mid-grid, room all round
            self.level[:] = num_levels // 2
        self.tile = torch.randint(0, num_tiles, (num_envs,), generator=gen, device=device)

    @property
    def terrain_active(self) -> bool:
        return self.terrain_cfg.curriculum and self.terrain_cfg.fixed_level is None and self.num_levels > 1

    def set_iteration(self, iteration: int) -> None:
        self.iteration = int(iteration)
        if self.cfg.command_frame == "curriculum":
            self.use_control_frame[:] = self.iteration >= self.cfg.switch_iteration

    @property
    def min_base_height(self) -> float:
        """The torso-height termination [m] at the current iteration (terminations.min_base_height without
        a ramp)."""
        start, final = self.cfg.min_base_height_start, self.final_min_base_height
        if start is None:
            return final
        first, last = self.cfg.min_base_height_iterations
        w = min(max((self.iteration - first) / (last - first), 0.0), 1.0)
        return start + w * (final - start)

    def active_reward_changes(self) -> list:
        """The reward changes in force at the current iteration, earliest first (later ones win)."""
        changes = sorted(self.cfg.reward_changes, key=lambda c: c.iteration)  # stable: file order within one
        return [c for c in changes if c.iteration <= self.iteration]

    def active_command_changes(self) -> list:
        """The command changes in force at the current iteration, earliest first (later ones win)."""
        changes = sorted(self.cfg.command_changes, key=lambda c: c.iteration)
        return [c for c in changes if c.iteration <= self.iteration]

    def control_frame_at(self, iteration: int) -> bool:
        """The frame a policy trained to ``iteration`` ends in: C for control, for mixture (which trains
        both) and for curriculum after the switch; B otherwise."""
        mode = self.cfg.command_frame
        return mode in ("control", "mixture") or (mode == "curriculum" and iteration >= self.cfg.switch_iteration)

    def reset_frames(self, ids: torch.Tensor) -> None:
        """Command frame of the envs starting a new episode."""
        mode = self.cfg.command_frame
        if mode == "mixture":
            u = torch.rand(len(ids), generator=self.gen, device=self.device)
            self.use_control_frame[ids] = u < self.cfg.mixture_fraction
        else:
            self.use_control_frame[ids] = mode == "control" or (
                mode == "curriculum" and self.iteration >= self.cfg.switch_iteration)

    def update_terrain(self, ids: torch.Tensor, mean_vel_error: torch.Tensor, fell: torch.Tensor) -> None:
        """Move the envs ``ids`` between levels from their episode's tracking (n,) and falls (n,)."""
        if not self.terrain_active or len(ids) == 0:
            return
        up = (mean_vel_error < self.terrain_cfg.promote_error) & ~fell
        down = (mean_vel_error > self.terrain_cfg.demote_error) | fell
        level = self.level[ids] + up.long() - down.long()
        top = level >= self.num_levels
        random_level = torch.randint(0, self.num_levels, (len(ids),), generator=self.gen, device=self.device)
        self.level[ids] = torch.where(top, random_level, level.clamp_min(0))
        self.tile[ids] = torch.randint(0, self.num_tiles, (len(ids),), generator=self.gen, device=self.device)

    def state_dict(self) -> dict[str, torch.Tensor]:
        """Where the envs stand on the terrain curriculum (saved in a checkpoint, so a resumed run or a new stage
        goes on from there instead of climbing again from level 0)."""
        return {"terrain_level": self.level.cpu().clone(), "terrain_tile": self.tile.cpu().clone()}

    def load_state_dict(self, state: dict) -> str | None:
        """Restore ``state_dict`` when this env runs the terrain curriculum with as many envs; says what it did
        (None: nothing to restore, e.g. an evaluation env). The envs move to their levels at their next reset."""
        level = state.get("terrain_level")
        if not self.terrain_active or level is None:
            return None
        if level.shape != self.level.shape:
            return f"terrain levels not restored: the checkpoint has {level.numel()} envs, this run {self.level.numel()}"
        self.level.copy_(level.clamp(0, self.num_levels - 1).to(self.level))
        self.tile.copy_(state["terrain_tile"].clamp(0, self.num_tiles - 1).to(self.tile))
        return f"terrain levels restored (mean {self.level.float().mean().item():.2f}; each env moves at its reset)"

    def log(self) -> dict[str, float]:
        log = {
            "curriculum/control_frame_fraction": self.use_control_frame.float().mean().item(),
            "curriculum/terrain_level": self.level.float().mean().item(),
            "curriculum/iteration": float(self.iteration),
        }
        if self.cfg.min_base_height_start is not None:
            log["curriculum/min_base_height"] = self.min_base_height
        if self.cfg.reward_changes:
            log["curriculum/reward_changes"] = float(len(self.active_reward_changes()))
        return log
