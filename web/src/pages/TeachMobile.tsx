export function TeachMobile() {
  return <h1>Teach (mobile robot)</h1>;
}
