# Latent-to-observation kernel (mirrors rehabgp.models.kernels.make_kernel)
name: matern32
variance: 1.0
lengthscale: 1.0
ard: false
variance_constraint: null     # e.g. {greater_than: 0.01} or {interval: [0.1, 10.0]}
lengthscale_constraint: null  # e.g. {greater_than: 0.2}
variance_prior: null          # e.g. {name: LogNormal, args: [0.0, 1.0]}
lengthscale_prior: null
