// One independent VDA 5050 2.0.0 vehicle for Loadmaster's tests: vda-5050-lib's AgvController
// driving its VirtualAgvAdapter. Usage: node virtual_agv.js '<options as JSON>' with
// {brokerUrl, interfaceName, manufacturer, serialNumber, mapId, x, y, theta, lastNodeId,
//  timeLapse, tickRate, vehicleSpeed}. Prints "READY" once connected; SIGTERM stops it cleanly, so its
// connection goes OFFLINE (SIGKILL leaves the broker to publish its last will instead).
"use strict";

const { AgvController, VirtualAgvAdapter } = require("vda-5050-lib");

async function main() {
    const options = JSON.parse(process.argv[2] || "{}");
    const agvId = { manufacturer: options.manufacturer, serialNumber: options.serialNumber };
    const clientOptions = {
        interfaceName: options.interfaceName || "uagv",
        transport: { brokerUrl: options.brokerUrl },
        vdaVersion: "2.0.0",
    };
    const controllerOptions = {
        agvAdapterType: VirtualAgvAdapter,
        publishVisualizationInterval: 0,
    };
    const adapterOptions = {
        initialPosition: {
            mapId: options.mapId,
            x: options.x,
            y: options.y,
            theta: options.theta || 0,
            lastNodeId: options.lastNodeId,
        },
        timeLapse: options.timeLapse || 1,
        tickRate: options.tickRate || 5,
        vehicleSpeed: options.vehicleSpeed || 2,
    };
    const controller = new AgvController(agvId, clientOptions, controllerOptions, adapterOptions);
    await controller.start();
    process.stdout.write("READY\n");
    const stop = async () => {
        await controller.stop();
        process.exit(0);
    };
    process.on("SIGTERM", stop);
    process.on("SIGINT", stop);
}

main().catch(error => {
    process.stderr.write(`virtual AGV failed: ${error && error.stack ? error.stack : error}\n`);
    process.exit(1);
});
