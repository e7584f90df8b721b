// One block on the canvas: its name, typed data ports (inputs left, outputs right), the control
// arrow in (top) and out (bottom: success and failure, or a branch's true and false), and a
// badge on a trainable primitive that has not been taught yet. Every handle's title says its
// type and meaning; while a wire is dragged, each input is green where the engine lets it fit
// and grey (with the engine's reason in its title) where it does not.
import { createContext, useContext, useEffect, useState } from "react";
import { Handle, Position, type NodeProps } from "@xyflow/react";
import type { FlowNode } from "./graph";
import type { PortDoc, TypeDoc } from "./types";

export interface WireState {
  fits: boolean;
  reason: string | null;
}

export interface EditorState {
  types: Map<string, TypeDoc>;
  /** while a data wire is dragged: "node.port" -> whether it fits there */
  wires: Record<string, WireState> | null;
  /** the node a control arrow is being dragged from */
  controlFrom: string | null;
  setValue: (node: string, port: string, value: string) => void;
  setArgs: (node: string, args: string[]) => void;
}

export const EditorContext = createContext<EditorState>({
  types: new Map(),
  wires: null,
  controlFrom: null,
  setValue: () => {},
  setArgs: () => {},
});

/** The objects a nested behavior's VARIABLES are bound to, typed as words and kept on blur. */
function ArgsField({ id, args, variables, readOnly }: { id: string; args: string[]; variables: string[]; readOnly: boolean }) {
  const editor = useContext(EditorContext);
  const [text, setText] = useState(args.join(" "));
  useEffect(() => setText(args.join(" ")), [args]);
  const commit = () => {
    const next = text.split(/\s+/).filter(Boolean);
    if (next.join(" ") !== args.join(" ")) editor.setArgs(id, next);
  };
  return (
    <div className="pnode-argsrow" title={`the objects for ${variables.join(", ")}`}>
      args{" "}
      <input
        className="nodrag port-literal args"
        aria-label={`${id} args`}
        value={text}
        placeholder={variables.join(", ")}
        disabled={readOnly}
        onChange={(e) => setText(e.target.value)}
        onBlur={commit}
        onKeyDown={(e) => e.key === "Enter" && commit()}
      />
    </div>
  );
}

function typeLine(types: Map<string, TypeDoc>, name: string): string {
  const t = types.get(name);
  if (!t) return name;
  return `${name}${t.parent ? ` (a kind of ${t.parent})` : ""}: ${t.doc}`;
}

function portTitle(types: Map<string, TypeDoc>, port: PortDoc, direction: string): string {
  const need = direction === "input" ? (port.required ? "required" : "optional") : "output";
  const doc = port.doc ? ` - ${port.doc}` : "";
  return `${port.name} (${port.type}, ${need})${doc}\n${typeLine(types, port.type)}`;
}

const OUTCOMES: Record<string, string> = {
  success: "on success: the next node when this one succeeds",
  failure: "on failure: the recovery path when this one fails",
  true: "true: the way to go when the condition holds",
  false: "false: the way to go when the condition does not hold",
};

export function ProgramNode({ id, data }: NodeProps<FlowNode>) {
  const editor = useContext(EditorContext);
  const n = data.node;
  const title = n.primitive ?? n.behavior ?? n.control ?? "?";
  const outcomes = n.control === "branch" ? ["true", "false"] : ["success", "failure"];
  const rows = Math.max(n.inputs.length, n.outputs.length);
  const untrained = n.trainable && !n.trained;
  const controlTarget = editor.controlFrom !== null && editor.controlFrom !== id;
  return (
    <div
      className={`pnode kind-${n.kind}${n.problem ? " has-problem" : ""}${data.readOnly ? " readonly" : ""}`}
      data-testid={`node-${id}`}
      data-ref={title}
      title={n.problem || undefined}
    >
      <Handle
        type="target"
        position={Position.Top}
        id="ctl:in"
        className={`ctl-handle${controlTarget ? " fits" : ""}`}
        title="control in: runs when an arrow into it is taken"
      />
      <div className="pnode-head">
        <span className="pnode-ref">{title}</span>
        {data.start && <span className="pnode-tag">start</span>}
        {untrained && (
          <span className="pnode-badge" data-testid={`untrained-${id}`} title="untrained: this primitive asks for a demonstration when it first runs">
            untrained
          </span>
        )}
        {n.trained && <span className="pnode-tag trained">trained</span>}
      </div>
      <div className="pnode-id">
        {id}
        {n.args.length > 0 && <span className="pnode-args"> ({n.args.join(", ")})</span>}
        {n.kind === "behavior" && <span className="pnode-hint"> · double-click to open</span>}
      </div>
      {n.kind === "behavior" && (n.variables?.length ?? 0) > 0 && (
        <ArgsField id={id} args={n.args} variables={n.variables ?? []} readOnly={data.readOnly} />
      )}
      <div className="pnode-ports">
        {Array.from({ length: rows }, (_, i) => {
          const input = n.inputs[i];
          const output = n.outputs[i];
          const key = input ? `${id}.${input.name}` : "";
          const state = input && editor.wires ? editor.wires[key] : undefined;
          const wired = input ? data.external[input.name] : undefined;
          const literal = input && editor.types.get(input.type)?.literal;
          return (
            <div className="pnode-row" key={i}>
              <div className="pnode-in">
                {input && (
                  <>
                    <Handle
                      type="target"
                      position={Position.Left}
                      id={`in:${input.name}`}
                      className={`port-handle${state ? (state.fits ? " fits" : " refused") : ""}`}
                      title={
                        portTitle(editor.types, input, "input") +
                        (state && !state.fits && state.reason ? `\nrefused: ${state.reason}` : "")
                      }
                      data-testid={`in-${id}-${input.name}`}
                      data-fits={state ? String(state.fits) : undefined}
                    />
                    <span className="port-name" title={portTitle(editor.types, input, "input")}>
                      {input.name}
                      <span className="port-type">{input.type}</span>
                    </span>
                    {wired && <span className="port-value">{wired}</span>}
                    {literal && !wired && (
                      <input
                        className="nodrag port-literal"
                        aria-label={`${id} ${input.name}`}
                        value={n.values[input.name] ?? ""}
                        placeholder={editor.types.get(input.type)?.example || input.type}
                        disabled={data.readOnly}
                        onChange={(e) => editor.setValue(id, input.name, e.target.value)}
                      />
                    )}
                  </>
                )}
              </div>
              <div className="pnode-out">
                {output && (
                  <>
                    <span className="port-name" title={portTitle(editor.types, output, "output")}>
                      <span className="port-type">{output.type}</span>
                      {output.name}
                    </span>
                    <Handle
                      type="source"
                      position={Position.Right}
                      id={`out:${output.name}`}
                      className="port-handle"
                      title={portTitle(editor.types, output, "output")}
                      data-testid={`out-${id}-${output.name}`}
                    />
                  </>
                )}
              </div>
            </div>
          );
        })}
      </div>
      <div className="pnode-outcomes">
        {outcomes.map((when) => (
          <span key={when} className={`outcome outcome-${when}`}>
            {when}
            <Handle
              type="source"
              position={Position.Bottom}
              id={`ctl:${when}`}
              className={`ctl-handle ctl-${when}`}
              title={OUTCOMES[when]}
              data-testid={`ctl-${id}-${when}`}
            />
          </span>
        ))}
      </div>
    </div>
  );
}
