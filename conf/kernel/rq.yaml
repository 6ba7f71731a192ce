# Latent-to-observation kernel (mirrors rehabgp.models.kernels.make_kernel)
name: rq
variance: 1.0
lengthscale: 1.0
ard: false
variance_prior: null
lengthscale_prior: null
scale_mixture: 1.0
