"""Analysis of finished runs: aggregate records, Wilcoxon statistics, tables and figures
(docs/method.md §13). Reads the evolution records (parquet, JSON); never the Snakemake object."""
