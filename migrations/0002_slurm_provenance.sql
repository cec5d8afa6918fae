-- Schema version 2: where a run ran when it ran as a SLURM array task (`jetcut submit`).
ALTER TABLE runs ADD COLUMN slurm_job_id TEXT;      -- SLURM_ARRAY_JOB_ID
ALTER TABLE runs ADD COLUMN slurm_task_id INTEGER;  -- jetcut's task index (array index + offset)
