"""In the instructor edition, a link to an exercise page leads to that exercise's solutions.

The student book lists ``exercises/<id>`` (the student notebook); the instructor edition
(``make book-instructor``, its table of contents made by ``tools/instructor_book.py``) lists
``exercises/src/<id>`` (the source, with solutions) in its place. A chapter's link to
``../exercises/<id>.ipynb`` would there point at a page the edition does not have (Sphinx:
"Unknown source document"); this transform points it at the solution page. The other way
round, a solution page's own links are written for the student notebook made from it, one
folder up (``exercises/``): ``../book/run_yourself.md`` there means ``book/run_yourself``.
In the student book every exercise page exists, and no link changes.
"""

import posixpath

from sphinx import addnodes
from sphinx.transforms.post_transforms import SphinxPostTransform

STUDENT, SOLUTIONS = "exercises/", "exercises/src/"


def solution_page(target, pages):
    """The page a link to ``target`` should open, given the edition's ``pages``.

    >>> solution_page("exercises/ex_3_1_inertia", {"exercises/src/ex_3_1_inertia"})
    'exercises/src/ex_3_1_inertia'
    >>> solution_page("exercises/ex_3_1_inertia", {"exercises/ex_3_1_inertia"})
    'exercises/ex_3_1_inertia'
    >>> solution_page("chapters/3_2_2_pendulum", set())
    'chapters/3_2_2_pendulum'
    """
    if target in pages or not target.startswith(STUDENT) or target.startswith(SOLUTIONS):
        return target
    moved = SOLUTIONS + target.removeprefix(STUDENT)
    return moved if moved in pages else target


def student_relative_page(source, link, pages):
    """The page a solution page ``source`` means by the relative ``link`` (written for the student
    notebook, one folder up), or None when it names no page of the edition.

    >>> student_relative_page("exercises/src/ex_3_1_inertia", "../book/run_yourself.md", {"book/run_yourself"})
    'book/run_yourself'
    >>> student_relative_page("chapters/3_2_2_pendulum", "../book/run_yourself.md", {"book/run_yourself"}) is None
    True
    """
    if not source.startswith(SOLUTIONS) or "://" in link:
        return None
    page = posixpath.splitext(posixpath.normpath(posixpath.join(STUDENT, link.split("#")[0])))[0]
    return page if page in pages else None


class ExerciseLinksToSolutions(SphinxPostTransform):
    default_priority = 8  # before MyST resolves links to documents (priority 9)

    def run(self, **kwargs):
        pages = self.env.found_docs
        for node in self.document.findall(addnodes.pending_xref):
            if node.get("reftype") != "myst":
                continue
            if node.get("refdomain") == "doc":
                node["reftarget"] = solution_page(node["reftarget"], pages)
            elif (page := student_relative_page(self.env.docname, node["reftarget"], pages)) is not None:
                node["refdomain"], node["reftarget"], node["reftargetid"] = "doc", page, None


def setup(app):
    app.add_post_transform(ExerciseLinksToSolutions)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
