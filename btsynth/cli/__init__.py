"""The command line: one module per command (`commands`), the worlds' and studies' options
(`worlds`, `studies`), and every file btsynth reads or writes (`files`).

No library package imports it (DESIGN.md §1): it sits on top of `bt_study`, `bt_synth`,
`bt_runtime` and `ppddl`, and each command imports what it needs when it runs.
"""
