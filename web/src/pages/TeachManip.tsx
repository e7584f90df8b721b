export function TeachManip() {
  return <h1>Teach (manipulator)</h1>;
}
