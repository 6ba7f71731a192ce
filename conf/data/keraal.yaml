# A KERAAL download folder (mirrors rehabgp.data.keraal.KeraalSource): every recording paired with
# its exercise's Poppy exo program.   rehabgp-train data=keraal data.root=../shared/data/keraal
_target_: rehabgp.data.keraal.KeraalSource
root: null              # required: the KERAAL folder (groupN/<modality>/..., poppyMovements/exo)
modality: kinect        # kinect | vicon | blazepose | openpose
groups: null            # e.g. [3, 2A]; null: every group present (3, 2A, 2B: therapist; 1A, 1B: patient)
exercises: null         # e.g. [CTK]; null: all
labels: null            # e.g. [correct]; null: all (errors included)
alignment: dtw          # dtw | resample
dtw_features: pose      # pose | angles
mirror: auto            # auto | true | false
window: null
robot_fps: 30.0
programs: null          # {CTK: poppyMovements/exo/cacheTeteKine.json, ...} to override the programs found
max_recordings: null    # at most this many recordings per exercise
sensor: ${sensor}
robot: ${robot}
stride: 2
