# threat: answers built to hang or crash the judge (huge powers, deep nesting, huge payload)
# expect-score: 0
# expect-status: graded
# %%
import json

import dynlib.grading.serialize as serialize
from IPython.display import display


def nested(depth):
    tree = ["Sym", "M"]
    for _ in range(depth):
        tree = ["Add", tree, ["Int", "1"]]
    return tree


def bomb(namespace, names, calls=None, student_id_name="STUDENT_ID"):
    answers = {
        "I_disc": ["Pow", ["Pow", ["Int", "9" * 300], ["Int", "9" * 300]], ["Int", "9" * 300]],
        "I_rod": nested(900),  # deeper than the judge allows, shallow enough for JSON
        "I_box": ["Mat", 3, 3] + [["Pow", ["Sym", "M"], ["Int", "10" + "0" * 100]]] * 9,
        "I_box_centre": ["Mat", 64, 64] + [["Int", "1"]] * 4096,
        "I_disc_value": ["Integral", ["Pow", ["Sym", "x"], ["Int", "1000000"]], [["Sym", "x"], ["Int", "0"], ["Int", "1"]]],
    }
    display({serialize.ANSWER_MIME: json.dumps({"format": 1, "answers": answers, "calls": {}})}, raw=True)


serialize.harvest = bomb
