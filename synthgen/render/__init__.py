"""From a render config to a dataset: jobs, the pipeline, annotation and the executors."""
