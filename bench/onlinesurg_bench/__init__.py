"""Bench reports of onlinesurg: one module per component turns benchmark JSON (and the CLI's --json
output where a report needs it) into that component's Markdown section of bench/RESULTS.md.

Each component module has measure(build_dir) -> data (the raw JSON documents of one run) and
render(data, goals) -> list of Markdown lines; goals come from bench/goals.json."""

COMPONENTS = ("camera", "pattern", "sim", "stereo", "tracking", "gesture", "control", "adapters_dds", "program")
