"""Analysis of finished runs: aggregate records, Wilcoxon statistics, tables and figures
(SPEC.md §10). Reads the evolution records (parquet, JSON); never the Snakemake object."""
