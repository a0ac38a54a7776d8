"""Reading what a HIL run left in its folder: hil-run.sh's verdict and tests/hil/host_netns_verdict.py."""
import json


def load_json(folder, name, problems):
    """folder/name parsed, or {} with the reason appended to problems."""
    try:
        with open(f"{folder}/{name}") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        problems.append(f"{name}: {e}")
        return {}
