"""Analysis of finished runs: aggregate records, Wilcoxon statistics, tables and statistical
figures (docs/method.md §13). Reads the evolution records (parquet, JSON); never the Snakemake
object, never the simulator. Pictures of robots and terrains are `evomorph.viz`."""
