"""`rmini diagram`: render the simulation diagram to diagrams/ (or check it is current)."""

from __future__ import annotations


def add_parser(subparsers):
    parser = subparsers.add_parser("diagram", help="render the simulation diagram (Graphviz) into diagrams/")
    parser.add_argument("--check", action="store_true", help="do not write; exit 1 if diagrams/ is out of date")
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.simulation import diagram_render

    if args.check:
        problems = diagram_render.check()
        for problem in problems:
            print(problem)
        print("diagrams: " + ("OUT OF DATE (run `rmini diagram`)" if problems else "up to date"))
        return 1 if problems else 0
    for path in diagram_render.render(diagram_render.simulation_dot()):
        print(f"wrote {path}")
    return 0
