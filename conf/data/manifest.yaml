# A paired training set described by a CSV manifest (mirrors rehabgp.data.manifest.ManifestSource):
#   rehabgp-train data=manifest data.manifest=PATH [data.alignment=dtw]
# columns sequence,exercise,role,label,human,robot[,split][,subject]; paths relative to the manifest
_target_: rehabgp.data.manifest.ManifestSource
manifest: null          # required: the CSV file (relative to the launch directory)
alignment: resample     # resample (time normalisation) | dtw (on the human retargeted to the robot)
dtw_features: pose      # pose (robot forward kinematics of the angles) | angles
mirror: false           # true | false | auto: pair a human who mirrored the robot with the program's mirror image
window: null            # DTW band half-width (frames)
robot_fps: 30.0         # exo programs are sampled at it, mov/Move files resampled to it
exercises: null         # keep only these exercises
max_gap: null           # longest untracked gap the loaders interpolate (null: each loader's default)
sensor: ${sensor}       # recordings are checked to encode in it; the retargeting reads it
robot: ${robot}
# training uses every stride-th frame (exact GPs cost O(N^3))
stride: 2
