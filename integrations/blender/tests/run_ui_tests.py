"""The Explode operator's modal path in Blender's real UI (under Xvfb):

    xvfb-run blender --factory-startup --enable-event-simulate \
        --python run_ui_tests.py -- --exploder BIN --zip exploder_blender.zip --work DIR

Explode from the panel (`INVOKE_DEFAULT`: timer, progress, import at the end), then a
long run stopped by a simulated Esc key, then one stopped by the panel's Cancel button.
The panel draws (idle, and while a run goes on). The add-on is installed from the zip.
Prints `4 passed, 0 failed` and exits 0, else
exits 1. Blender runs the steps from `bpy.app.timers` so that its event loop (and the
operator's modal handler) runs between them.
"""

import argparse
import os
import sys
import traceback
from collections.abc import Callable, Iterator

import bpy

A = argparse.ArgumentParser()
A.add_argument("--exploder", required=True)
A.add_argument("--zip", required=True)
A.add_argument("--work", required=True)
ARGS = A.parse_args(sys.argv[sys.argv.index("--") + 1 :])
TIMEOUT_TICKS = 600  # of 0.1 s


def setup() -> bpy.types.Object:
    bpy.ops.preferences.addon_install(filepath=ARGS.zip, overwrite=True)
    bpy.ops.preferences.addon_enable(module="exploder_blender")
    prefs = bpy.context.preferences.addons["exploder_blender"].preferences
    prefs.exploder_path, prefs.engine = ARGS.exploder, "cpu"
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=1)
    ob = bpy.context.active_object
    bpy.ops.exploder.add_bomb()
    bpy.context.view_layer.objects.active = ob
    bpy.context.scene.exploder.output_dir = os.path.join(ARGS.work, "ui")
    return ob


def invoke(ob: bpy.types.Object, subdivision: int, frames: int) -> None:
    ob.hide_set(False)
    bpy.context.view_layer.objects.active = ob
    s = bpy.context.scene.exploder
    s.subdivision, s.frame_start, s.frame_end = subdivision, 0, frames
    w = bpy.context.window_manager.windows[0]
    area = next(a for a in w.screen.areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(window=w, area=area):
        r = bpy.ops.exploder.explode("INVOKE_DEFAULT")
    assert r == {"RUNNING_MODAL"}, r


def steps() -> Iterator[None]:
    """Yields to Blender's event loop between checks (a generator of test steps)."""
    ob = setup()
    from exploder_blender import explode  # importable once installed

    results: list[tuple[str, str | None]] = []

    def wait(cond: Callable[[], bool]) -> Iterator[None]:
        for _ in range(TIMEOUT_TICKS):
            if cond():
                return
            yield
        raise TimeoutError("timed out")

    def case(name: str, body: Callable[[], Iterator[None]]) -> Iterator[None]:
        try:
            yield from body()
            results.append((name, None))
            print(f"ok   {name}", flush=True)
        except Exception:
            results.append((name, traceback.format_exc()))
            print(f"FAIL {name}\n{traceback.format_exc()}", flush=True)
            job = explode.running_job()
            if job is not None:
                job.cancel()

    def modal_explode() -> Iterator[None]:
        invoke(ob, 2, 12)
        assert explode.running_job() is not None
        yield from wait(lambda: explode.running_job() is None)
        res = bpy.data.objects.get(f"{ob.name}_exploded")
        assert res is not None and len(res.data.vertices) == 3 * 20 * 4
        assert res.modifiers[0].type == "MESH_CACHE"

    def stop(by_esc: bool) -> Callable[[], Iterator[None]]:
        def body() -> Iterator[None]:
            invoke(ob, 16, 20000)
            job = explode.running_job()
            assert job is not None
            yield from wait(lambda: job.done > 0)  # the progress bar parsed
            assert job.total == 20001 and job.proc.poll() is None
            w = bpy.context.window_manager.windows[0]
            if by_esc:
                w.event_simulate(type="ESC", value="PRESS")
            else:
                area = next(a for a in w.screen.areas if a.type == "VIEW_3D")
                with bpy.context.temp_override(window=w, area=area):
                    bpy.ops.exploder.cancel()
            yield from wait(lambda: explode.running_job() is None)
            assert job.proc.returncode is not None, "the process is stopped"
            assert not os.path.exists(job.workdir), "its folder is removed"

        return body

    def panel_draws() -> Iterator[None]:
        """The panel draws without an error, idle and while a run goes on (a copy in
        the sidebar's default Item tab, so that it is on screen)."""
        draws: list[bool] = []
        errors: list[str] = []

        class Probe(explode.EXPLODER_PT_panel):
            bl_idname = "EXPLODER_PT_probe"
            bl_category = "Item"

            def draw(self, context: bpy.types.Context) -> None:
                try:
                    super().draw(context)
                    draws.append(explode.running_job() is not None)
                except Exception:
                    errors.append(traceback.format_exc())

        bpy.utils.register_class(Probe)
        w = bpy.context.window_manager.windows[0]
        area = next(a for a in w.screen.areas if a.type == "VIEW_3D")
        area.spaces.active.show_region_ui = True
        bombs = [o for o in bpy.data.objects if o.get("exploder_bomb")]
        bpy.context.view_layer.objects.active = bombs[0]  # the bomb's box too

        def drawn(running: bool) -> bool:
            area.tag_redraw()
            return running in draws or bool(errors)

        yield from wait(lambda: drawn(False))
        invoke(ob, 16, 20000)
        yield from wait(lambda: drawn(True))
        explode.running_job().cancel()
        bpy.ops.exploder.cancel()
        yield from wait(lambda: explode.running_job() is None)
        bpy.utils.unregister_class(Probe)
        assert not errors, errors[0]

    yield from case("panel_draws", panel_draws)
    yield from case("modal_explode", modal_explode)
    yield from case("esc_cancels", stop(True))
    yield from case("cancel_button", stop(False))
    failed = [n for n, e in results if e]
    print(f"{len(results) - len(failed)} passed, {len(failed)} failed", flush=True)
    sys.stdout.flush()
    os._exit(1 if failed else 0)


def main() -> None:
    it = steps()

    def tick() -> float | None:
        try:
            next(it)
        except StopIteration:
            return None
        except Exception:
            traceback.print_exc()
            sys.stdout.flush()
            os._exit(1)
        return 0.1

    bpy.app.timers.register(tick, first_interval=0.5)


main()
