"""The bundled worlds, each a `bt_runtime.world.World`.

- `table`: scripted states, one per tick (a recorded session replayed);
- `model`: the MDP a tree was compiled from, sampled (DESIGN.md §9);
- `gobot`: GoBot's room, robot and toddler (GoBot paper §3);
- `nao_prompting`: NAO's storytelling session with a child and a hidden Wizard
  (NAO prompting paper §3-4);
- `imitation`: NAO's imitation game with a child and the grader (NAO imitation paper §II);
- `aba`: the ABA emotion-recognition trials with a therapist and a child (ABA paper §III).

Each world's parameters are documented, with their sources, in its TOML file of defaults.
"""
