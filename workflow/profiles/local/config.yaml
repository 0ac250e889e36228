# One machine (snakemake --profile workflow/profiles/local): cells run side by side up to
# the cores given, each with the threads its rule declares.
cores: 2
keep-going: true                  # a failed cell does not stop the others
rerun-incomplete: true            # a killed run resumes: incomplete cells are rerun
