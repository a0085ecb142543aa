"""Many runs of a scenario, on Dask distributed: a sweep file -> trials -> a results folder."""
