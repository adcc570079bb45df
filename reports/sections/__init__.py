"""The report's sections, one module each: `scenario` (each run's pages), `rate_study`,
`redundancy`, `held_object`, `trees`, `singularity`, `robustness`, and the `title` page; `common`
holds what several of them draw. `reports.report.SECTIONS` lists their section builders in order."""
