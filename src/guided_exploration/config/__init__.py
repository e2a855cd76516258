"""The configuration: params.yaml composed from conf/, and its check before any data is read."""
