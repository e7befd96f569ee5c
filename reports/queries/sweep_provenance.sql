-- Index (not a figure): where and when the sweep ran.
SELECT sweep_id, grid_name, git_commit, host, started_at, finished_at, jobs, build_flags, grid_text
FROM sweeps
ORDER BY sweep_id;
