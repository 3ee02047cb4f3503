"""Generated GDDL workspaces of a given size for benchmarks: copies of a block of
declarations covering every domain (with k-suffixed names), in files of ~10 KB, plus one
file importing the example URDFs."""
from __future__ import annotations

from pathlib import Path

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "spray_bottle"

HEADER = f'''import "{(EXAMPLE / "urdf" / "spray_bottle.urdf").as_posix()}"
import "{(EXAMPLE.parent / "hands" / "urdf" / "sdh.urdf").as_posix()}"
VF1: VirtualFinger
VF2: VirtualFinger
'''

BLOCK = '''
origin_{k}: Point
[orientation_{k}]: OrientationFrame
{{base_{k}}}: Frame(origin_{k}, [orientation_{k}])
{{cone_{k}}}: Frame(origin_{k}, [orientation_{k}])
Body{k}: Body
ConeBody{k}: Body
cone_pose_{k}: Pose({{cone_{k}}}|ConeBody{k}, {{base_{k}}}|Body{k}, [orientation_{k}],
  PositionVector(15 cm, 0 m, 30 cm), RollPitchYawAngle(0 rad, 90 deg, 0 rad))
carry_affordance_{k}: Affordance {{ description: "carry {k}" }}
BodyRegion{k}: RealRegion {{ origin: {{base_{k}}} link: spray_bottle.base_link body: Body{k} }}
ConeRegion{k}: VirtualLink {{ origin: {{cone_{k}}} shape: Cone(20cm, 50cm) body: ConeBody{k} }}
object_{k}: Object {{
  kinematics: spray_bottle
  offered_affordances: [carry_affordance_{k}]
  regions: [BodyRegion{k}, ConeRegion{k}]
  frames: [{{base_{k}}}, {{cone_{k}}}]
  transformations: [cone_pose_{k}]
}}
move_{k} = MotionSpec {{
  xt: velocity 0 m.s^-1  yt: velocity 10 cm.s^-1  zt: velocity 0 m.s^-1
  axt: velocity 0 rad.s^-1  ayt: velocity 0 rad.s^-1  azt: force 0 N.m
}}
task_{k}: ManipulationTask {{
  required_affordances: [carry_affordance_{k}]
  gravity: AccelerationVector(0 m.s^-2, 0 m.s^-2, -9.81 m.s^-2)
  Decomposition {{
    carry: DirectManipulationTask {{
      Evaluation {{ ForceClosure EpsilonQuality {{ threshold: 0.01 }} }}
      type: MotionOriented
      task_frame: {{base_{k}}}
      motion: [move_{k}]
    }}
    spray: JointActivationTask {{
      Evaluation {{ RegionUsage {{ ConeRegion{k}: Forbidden BodyRegion{k}: Hint }} }}
      direction: Positive
      joint: spray_bottle.trigger_joint
    }}
  }}
}}
taxonomy_{k}: GraspTaxonomy by "bench" {{
  power: Category {{ wrap: Grasp {{ id: 0 virtual_fingers: [VF1, VF2] }} }}
  support: Category {{ hook: Grasp {{ id: 1 virtual_fingers: [VF1] }} }}
}}
hand_{k}: DextrousHand {{
  kinematics: sdh
  grasp_taxonomy: taxonomy_{k}
  KinematicAnnotation {{
    origin: {{base_{k}}}
    palm: Palm {{ links: [sdh.base_link, sdh.sdh_palm_link] }}
    thumb: Thumb {{ root: sdh.sdh_thumb_1_link tip: sdh.sdh_thumb_3_link }}
    finger: Finger {{ root: sdh.sdh_finger_21_link tip: sdh.sdh_finger_23_link }}
  }}
  SubConfigurations {{
    wrap: SubConfiguration {{
      semantics: taxonomy_{k}.power.wrap
      task_frame: {{base_{k}}}
      VirtualFingerMap {{ VF1: [palm] VF2: [thumb] }}
      Values {{
        sdh.sdh_thumb_2_joint: JointValue {{ open: -0.9854 rad close: 0.0 rad }}
        sdh.sdh_thumb_3_joint: JointValue {{ open: 0 deg close: 60 deg }}
        sdh.sdh_knuckle_joint: JointValue {{ open: 0 deg close: 0 deg }}
        sdh.sdh_finger_12_joint: JointValue {{ open: -0.9854 rad close: 0.0 rad }}
        sdh.sdh_finger_13_joint: JointValue {{ open: 0 deg close: 60 deg }}
      }}
    }}
    hook: SubConfiguration {{
      semantics: taxonomy_{k}.support.hook
      task_frame: {{base_{k}}}
      VirtualFingerMap {{ VF1: [finger] }}
      Values {{
        sdh.sdh_finger_22_joint: JointValue {{ open: -30 deg close: 50 deg }}
        sdh.sdh_finger_23_joint: JointValue {{ open: 0 deg close: 70 deg }}
      }}
    }}
  }}
}}
sampler_{k}: PlanarPoseSampler {{
  position_sampler: PlanarPositionSampler {{
    plane: Plane(PositionVector(0 m, 1 m), PositionVector(1 m, 0 m))
    v: RandomValueSampler(-10 cm, 10 cm)
    w: RandomValueSampler(-10 cm, 10 cm)
  }}
}}
prototype_{k}: GraspPrototype {{
  object: object_{k}
  task: task_{k}
  GraspTemplates {{
    t: GraspTemplate {{
      Strategies {{
        GraspStrategy {{ role: Main task: task_{k}.carry configuration: taxonomy_{k}.power.wrap }}
        GraspStrategy {{ role: Auxiliary task: task_{k}.spray configuration: taxonomy_{k}.support.hook }}
      }}
      Approach {{ sampler: sampler_{k} frame: {{base_{k}}} }}
    }}
  }}
}}
spec_{k}: GraspSpecification {{ manipulator: hand_{k} prototype: prototype_{k} }}
'''

FILE_SIZE = 10_000


def generate(folder: Path, total_bytes: int, package: str | None = None) -> list[Path]:
    """Write a workspace of about `total_bytes` into `folder`; returns the files. With
    `package`, every declaration is in that package (so the workspace can sit beside the
    examples without name clashes)."""
    folder.mkdir(parents=True, exist_ok=True)
    files = [folder / "common.gddl"]
    files[0].write_text(_wrap(HEADER, package), encoding="utf-8")
    k, written, n = 0, len(HEADER), 0
    while written < total_bytes:
        parts, size = [], 0
        while size < FILE_SIZE and written + size < total_bytes:
            block = BLOCK.format(k=k)
            parts.append(block)
            size += len(block)
            k += 1
        path = folder / f"part_{n:04d}.gddl"
        path.write_text(_wrap("".join(parts), package), encoding="utf-8")
        files.append(path)
        written += size
        n += 1
    return files


def _wrap(text: str, package: str | None) -> str:
    if package is None:
        return text
    imports = "".join(line + "\n" for line in text.splitlines() if line.startswith("import "))
    body = "".join(line + "\n" for line in text.splitlines() if not line.startswith("import "))
    return f"{imports}package {package} {{\n{body}}}\n"
