# MLflow tracking. uri: null means sqlite:///<launch dir>/mlflow.db (an explicit absolute URI;
# MLflow 3 deprecates its file store). Point it at a server with tracking.uri=http://host:5000.
uri: null
experiment: rehabgp
enabled: true
