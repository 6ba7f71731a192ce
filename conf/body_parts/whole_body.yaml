# One latent space for the whole upper body.
whole_body: {human: all, robot: all}
